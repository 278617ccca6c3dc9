"""Per-sample instruction counts from callgrind's combined dumps (one part per ADRC sample),
for benches/adrc_histogram.sh: `adrc_histogram.py NAME=FILE...` prints the per-scenario
statistics and a histogram as Markdown tables."""

import re
import sys

# glibc's pow@@GLIBC_2.29 and __ieee754_pow_fma, libm's libm::math::pow::pow.
POW = re.compile(r"(^|[^A-Za-z0-9])(__ieee754_)?pow(@|_|$)|::pow$")


def parts(path):
    """(total, pow instructions, pow calls) of each part that --dump-after wrote (not the exit
    dump)."""
    names, out = {}, []
    total = pow_cost = pow_calls = 0
    callee = ""
    trigger_ok = False
    current = None
    after_call = False
    with open(path) as f:
        for line in f:
            line = line.rstrip("\n")
            if line.startswith("part:"):
                if trigger_ok:
                    out.append((total, pow_cost, pow_calls))
                total = pow_cost = pow_calls = 0
                trigger_ok = False
                continue
            if line.startswith("desc: Trigger:"):
                trigger_ok = "--dump-after" in line
            elif line.startswith("summary:"):
                total = int(line.split()[1])
            elif line.startswith(("fn=", "cfn=")):
                m = re.match(r"c?fn=\((\d+)\)(?: (.*))?", line)
                if m.group(2) is not None:
                    names[m.group(1)] = m.group(2)
                if line.startswith("fn="):
                    current = names.get(m.group(1), "")
                else:
                    callee = names.get(m.group(1), "")
            elif line.startswith("calls="):
                after_call = True
                # Calls into pow from outside it (glibc's wrapper calls its kernel).
                if POW.search(callee) and not POW.search(current or ""):
                    pow_calls += int(line.split("=")[1].split()[0])
            elif line and (line[0].isdigit() or line[0] in "+-*"):
                # A cost line; the one after calls= is the callee's inclusive cost, not self.
                if after_call:
                    after_call = False
                elif current is not None and POW.search(current):
                    pow_cost += int(line.split()[1])
    if trigger_ok:
        out.append((total, pow_cost, pow_calls))
    return out


def percentile(sorted_values, q):
    """Nearest-rank percentile."""
    rank = max(1, -(-len(sorted_values) * q // 100))
    return sorted_values[int(rank) - 1]


def main():
    runs = [(arg.split("=", 1)[0], parts(arg.split("=", 1)[1])) for arg in sys.argv[1:]]
    print(
        "| scenario | samples | min | median | p99 | max | mean | powf in the max sample | "
        "powf calls there | powf share of all |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, samples in runs:
        totals = sorted(t for t, _, _ in samples)
        worst = max(samples)
        share = sum(p for _, p, _ in samples) / max(1, sum(t for t, _, _ in samples))
        print(
            f"| {name} | {len(totals)} | {totals[0]} | {percentile(totals, 50)} | {percentile(totals, 99)} | "
            f"{totals[-1]} | {sum(totals) / len(totals):.1f} | {worst[1]} ({100 * worst[1] / worst[0]:.0f} %) | "
            f"{worst[2]} | {100 * share:.0f} % |"
        )
    print()
    # Shared bins over all scenarios: 10 of equal width from the smallest count to the largest.
    values = [t for _, s in runs for t, _, _ in s]
    low, high = min(values), max(values)
    width = max(1, -(-(high - low + 1) // 10))
    print("| instructions | " + " | ".join(name for name, _ in runs) + " |")
    print("|---" * (len(runs) + 1) + "|")
    for b in range(low, high + 1, width):
        counts = [sum(1 for t, _, _ in s if b <= t < b + width) for _, s in runs]
        print(f"| {b}-{b + width - 1} | " + " | ".join(str(c) for c in counts) + " |")


if __name__ == "__main__":
    main()
