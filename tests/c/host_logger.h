/* The FMI logger and callbacks the C hosts (tests/c/closed_loop.c and the benchmark hosts in
 * benches/c) pass to fmi2Instantiate: messages to stderr. */
#ifndef HOST_LOGGER_H
#define HOST_LOGGER_H

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String format, ...) {
    (void)env;
    va_list args;
    va_start(args, format);
    fprintf(stderr, "[%s %d %s] ", name, status, category);
    vfprintf(stderr, format, args);
    fputc('\n', stderr);
    va_end(args);
}

static const fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};

#endif
