#!/usr/bin/env python3
"""Worst-case stack depth of a Thumb-2 (Cortex-M) ELF, from its disassembly.

Usage: arm_stack_usage.py ELF ROOT [ROOT ...]
  ROOT: a function's symbol, or its demangled name without the argument list
  (e.g. Reset_Handler, control_period).

Each function's frame is what its prologue reserves: 4 bytes per core register pushed
(push / stmdb sp!), 8 per double register (vpush) and every `sub sp, #n`. Calls are the direct
`bl`/`blx <label>` and the tail-call branches `b.w <other function>`; the depth of a function is
its frame plus the deepest of its callees, which over-estimates a tail call (whose caller's frame
is gone by then), so the result is an upper bound. Indirect calls (`blx rN`) and recursion cannot
be bounded this way: they are reported, and the script exits 1 when a root reaches one.
The whole image is analysed, newlib's math routines included: no per-function data is guessed.
"""

from __future__ import annotations

import re
import subprocess
import sys

FUNC = re.compile(r"^([0-9a-f]+) <([^>]+)>:$")
PUSH = re.compile(r"\b(?:push(?:\.w)?|stmdb(?:\.w)?\s+sp!,)\s*\{([^}]*)\}")
VPUSH = re.compile(r"\bvpush(?:\.\d+)?\s*\{([^}]*)\}")
SUBSP = re.compile(r"\bsub(?:s|w|\.w)?\s+sp,\s*(?:sp,\s*)?#(\d+)")
CALL = re.compile(r"\b(?:bl|blx)\s+[0-9a-f]+ <([^>+]+)>")
TAIL = re.compile(r"\bb(?:\.w)?\s+[0-9a-f]+ <([^>+]+)>")
INDIRECT = re.compile(r"\bblx\s+(r\d+|ip|lr)\b")


def count_regs(text: str, size: int) -> int:
    n = 0
    for part in text.split(","):
        part = part.strip()
        if "-" in part:
            a, b = part.split("-")
            n += int(re.sub(r"\D", "", b)) - int(re.sub(r"\D", "", a)) + 1
        elif part:
            n += 1
    return n * size


def parse(elf: str):
    out = subprocess.run(
        ["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", elf],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    frames: dict[str, int] = {}
    calls: dict[str, set[str]] = {}
    indirect: set[str] = set()
    current = None
    for line in out.splitlines():
        m = FUNC.match(line)
        if m:
            current = m.group(2)
            frames.setdefault(current, 0)
            calls.setdefault(current, set())
            continue
        if current is None or ":\t" not in line:
            continue
        insn = line.split(":\t", 1)[1]
        if m := PUSH.search(insn):
            frames[current] += count_regs(m.group(1), 4)
        elif m := VPUSH.search(insn):
            frames[current] += count_regs(m.group(1), 8)
        elif m := SUBSP.search(insn):
            frames[current] += int(m.group(1))
        if (m := CALL.search(insn)) or (m := TAIL.search(insn)) and m.group(1) != current:
            calls[current].add(m.group(1))
        if INDIRECT.search(insn):
            indirect.add(current)
    return frames, calls, indirect


def main() -> int:
    if len(sys.argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    elf, roots = sys.argv[1], sys.argv[2:]
    frames, calls, indirect = parse(elf)
    memo: dict[str, tuple[int, list[str]]] = {}
    problems: list[str] = []

    def depth(f: str, stack: tuple[str, ...]) -> tuple[int, list[str]]:
        if f in memo:
            return memo[f]
        if f in stack:
            problems.append(f"recursion through {f}")
            return 0, [f]
        if f in indirect:
            problems.append(f"indirect call in {f}")
        best, path = 0, []
        for g in sorted(calls.get(f, ())):
            d, p = depth(g, stack + (f,))
            if d > best:
                best, path = d, p
        memo[f] = (frames.get(f, 0) + best, [f] + path)
        return memo[f]

    names = sorted(frames)
    demangled = dict(
        zip(
            names,
            subprocess.run(
                ["arm-none-eabi-c++filt"],
                input="\n".join(names),
                check=True,
                capture_output=True,
                text=True,
            ).stdout.splitlines(),
        )
    )
    for root in roots:
        symbol = root if root in frames else None
        for name in names:
            if symbol is None and demangled.get(name, "").split("(")[0] == root:
                symbol = name
        if symbol is None:
            print(f"arm_stack_usage: no function {root} in {elf}", file=sys.stderr)
            return 1
        d, path = depth(symbol, ())
        print(f"worst-case stack from {root}: {d} bytes")
        for p in path:
            print(f"  {frames.get(p, 0):5d}  {demangled.get(p, p)[:110]}")
    for p in sorted(set(problems)):
        print(f"arm_stack_usage: cannot bound: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
