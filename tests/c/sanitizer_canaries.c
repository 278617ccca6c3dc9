/* Deliberate faults, one per argument, for `cargo xtask sanitize` to show that each sanitizer
 * build it uses reports what it is there to report (a run with no report means something only
 * if a run with a fault gives one):
 *
 *   heap-overflow  one byte written past a malloc'ed block      (AddressSanitizer)
 *   use-after-free a read of a freed block                       (AddressSanitizer)
 *   leak           a block never freed                           (LeakSanitizer)
 *   signed-overflow INT_MAX + 1                                  (UndefinedBehaviorSanitizer)
 *   race           two threads incrementing one int unguarded    (ThreadSanitizer)
 */
#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int shared;

static void *increment(void *unused) {
    (void)unused;
    for (int k = 0; k < 100000; k++) shared++;
    return NULL;
}

int main(int argc, char **argv) {
    if (argc != 2) return 2;
    volatile int sink = 0;
    if (!strcmp(argv[1], "heap-overflow")) {
        char *p = malloc(16);
        p[16] = 1;
        sink = p[0];
        free(p);
    } else if (!strcmp(argv[1], "use-after-free")) {
        int *p = malloc(sizeof *p);
        *p = 3;
        free(p);
        sink = *p;
    } else if (!strcmp(argv[1], "leak")) {
        void *volatile p = malloc(64);
        p = NULL;
    } else if (!strcmp(argv[1], "signed-overflow")) {
        volatile int big = INT_MAX;
        sink = big + 1;
    } else if (!strcmp(argv[1], "race")) {
        pthread_t a, b;
        pthread_create(&a, NULL, increment, NULL);
        pthread_create(&b, NULL, increment, NULL);
        pthread_join(a, NULL);
        pthread_join(b, NULL);
        sink = shared;
    } else {
        return 2;
    }
    printf("%d\n", sink);
    return 0;
}
