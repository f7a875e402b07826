#!/usr/bin/env bash
# Worst-case Thumb-2 instructions per firmware update on an emulated Cortex-M4F, beside the
# nominal one: builds examples/pil/pil_bench.cpp with arm-none-eabi-g++ (float, fpv4-sp-d16 hard
# float, -O2 and -Os, for Controllers 1+ and 2+), runs it on QEMU's netduinoplus2 (STM32F405)
# with one instruction per translation block and an execution trace, and counts the
# instructions of every measured call (from the first to the last trace line of measured_update
# or measured_frame, callees included). Prints min and max per case over the 25 calls (5 times
# along the pitch loop, 5 calls each), the estimated time at 168 MHz for 1.3 to 1.5 cycles per
# instruction and the margin against a 1 kHz period. QEMU counts instructions exactly and does
# not model cycles: the times are estimates (docs/embedded.md). A measurement, not a test.
#
# Usage: tools/qemu_worst_case.sh            (BUILD=dir to change build/qemu-worst-case)
set -euo pipefail
cd "$(dirname "$0")/.."
work=${BUILD:-build/qemu-worst-case}
for tool in qemu-system-arm arm-none-eabi-g++; do
  command -v "$tool" >/dev/null || { echo "error: $tool not found (apt-get install -y qemu-system-arm gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib)" >&2; exit 1; }
done
mkdir -p "$work"
fw=examples/firmware_loop
flags=(-std=c++17 -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -mthumb -ffunction-sections
       -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-math-errno
       -DEIGEN_NO_DEBUG -DEIGEN_DONT_VECTORIZE -DNDEBUG -Wall -Wextra -Wpedantic -Werror
       -Icpp/include -isystem /usr/include/eigen3 -I"$fw" -nostartfiles -T"$fw/cortex_m4f.ld"
       --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections)
echo "QEMU $(qemu-system-arm --version | head -n 1 | awk '{print $4}') netduinoplus2, arm-none-eabi-g++ $(arm-none-eabi-g++ -dumpversion), float"
echo "instructions per call (min .. max over 25 calls); time at 168 MHz for 1.3-1.5 cycles/instruction; margin = 1 ms - worst time"
printf "%-10s %-4s %-34s %8s %8s %16s %14s\n" controller opt case min max "us at 168 MHz" "1 kHz margin"
for controller in 1 2; do
  for opt in -O2 -Os; do
    elf="$work/pil_bench_${controller}${opt}.elf"
    arm-none-eabi-g++ "${flags[@]}" "$opt" -DFIRMWARE_CONTROLLER=$controller \
      examples/pil/pil_bench.cpp "$fw/startup_cortex_m4f.cpp" -o "$elf"
    qemu-system-arm -M netduinoplus2 -nographic -monitor none \
      -semihosting-config enable=on,target=native -kernel "$elf" -singlestep -d exec,nochain \
      -D "$elf.log"
    awk -v ctl="${controller}+" -v opt="$opt" '
      function close_segment() {
        if (seg >= 0 && first > 0) {
          c = order[seg % 9]; n = last - first + 1
          if (!(c in mn) || n < mn[c]) mn[c] = n
          if (!(c in mx) || n > mx[c]) mx[c] = n
        }
        first = 0
      }
      BEGIN {
        split("1 2 3 4 5 6 7 8 0", o, " "); for (i = 1; i <= 9; ++i) order[i - 1] = o[i]
        name[1] = "update, nominal"; name[2] = "update, saturated (all 6 axes)"
        name[3] = "update, fault: non-finite input"; name[4] = "update, fault: invalid rotation"
        name[5] = "update, attitude error ~ pi"; name[6] = "frame (81 B in, 37 B out), nominal"
        name[7] = "frame, bad checksum -> E reply"; name[8] = "frame, saturated"
        seg = -1; prev = ""
      }
      $1 == "Trace" {
        sym = $NF; ++line
        if (sym == "bench_mark" && prev != "bench_mark") { close_segment(); ++seg }
        if (sym ~ /measured_(update|frame)/) { if (!first) first = line; last = line }
        prev = sym
      }
      END {
        close_segment()
        for (c = 1; c <= 8; ++c) {
          lo = mx[c] * 1.3 / 168; hi = mx[c] * 1.5 / 168
          printf "%-10s %-4s %-34s %8d %8d %7.1f to %5.1f %13.1f%%\n", ctl, opt, name[c], mn[c], mx[c], lo, hi, 100 * (1000 - hi) / 1000
        }
      }' "$elf.log"
    rm -f "$elf.log"
  done
done
