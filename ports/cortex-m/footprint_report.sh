#!/usr/bin/env bash
# footprint_report.sh SCENARIO_ELF CALIBRATION_ELF REPORT BUILD_DIR
# Prints and writes the firmware footprint and cost report (see CMakeLists.txt).
set -euo pipefail
elf=$1 calib=$2 report=$3 build=$4
map=${elf%.elf}.map
qemu=(qemu-system-arm -M mps2-an500 -nographic -semihosting-config enable=on,target=native
      -icount shift=0)
{
  echo "# Revisit firmware footprint and cost (Cortex-M7, QEMU mps2-an500)"
  echo
  echo "## Image $(basename "$elf") (arm-none-eabi-size; bss includes the 64 KiB stack)"
  arm-none-eabi-size "$elf"
  read -r text data bss _ < <(arm-none-eabi-size "$elf" | tail -1)
  echo "RAM (data + bss + stack): $((data + bss)) bytes of the 2 MiB budget (linker-enforced)"
  echo "Flash (text + data): $((text + data)) bytes"
  echo
  echo "## Linked into the image, by component (from the linker map; bytes)"
  # Input sections of the memory map, summed per archive and kind.
  awk '
    function hex(s,   i, v) {
      v = 0; s = tolower(s); sub(/^0x/, "", s)
      for (i = 1; i <= length(s); i++) v = v * 16 + index("0123456789abcdef", substr(s, i, 1)) - 1
      return v
    }
    /^Linker script and memory map/ { in_map = 1; next }
    !in_map { next }
    /^ \.?[A-Za-z_.]/ { if (match($1, /^\.[A-Za-z_]+/)) section = $1 }
    {
      n = split($0, f, " ")
      if (n >= 3 && f[n-2] ~ /^0x/ && f[n-1] ~ /^0x/) {
        if (n >= 4 && f[1] ~ /^\./) section = f[1]
        size = hex(f[n-1]); file = f[n]
        if (size == 0) next
        comp = "other (libc, libgcc, libstdc++)"
        if (file ~ /librevisit_core\.a/) comp = "revisit::core"
        else if (file ~ /librevisit_ccd\.a/) comp = "libccd (single precision)"
        else if (file ~ /librevisit_scenario\.a/) comp = "scenario (ports/common)"
        else if (file ~ /revisit_cortexm|librevisit_cortexm_hal\.a/) comp = "ports/cortex-m runtime + HAL"
        else if (file ~ /firmware_scenario/) comp = "firmware main + static buffers"
        # Allocated sections only (debug info, comments and attributes take no target memory).
        if (section ~ /^\.(text|rodata|vectors|init_array|preinit_array|ARM\.ex|glue|vfp11|v4_bx)/) kind = "text"
        else if (section ~ /^\.data/) kind = "data"
        else if (section ~ /^\.(bss|stack)/ || section ~ /COMMON/) kind = "bss"
        else next
        sum[comp, kind] += size; comps[comp] = 1
      }
    }
    END {
      printf "%-34s %10s %10s %10s\n", "component", "text", "data", "bss"
      for (c in comps) printf "%-34s %10d %10d %10d\n", c, sum[c, "text"], sum[c, "data"], sum[c, "bss"]
    }' "$map" | (read -r header; echo "$header"; sort)
  echo
  echo "## Archives (arm-none-eabi-size -t, all objects whether linked or not)"
  for lib in core/librevisit_core.a librevisit_ccd.a ports/common/librevisit_scenario.a; do
    [ -f "$build/$lib" ] && printf '%-40s %s\n' "$lib" "$(arm-none-eabi-size -t "$build/$lib" | tail -1 | awk '{print "text=" $1 " data=" $2 " bss=" $3}')"
  done
  echo
  echo "## Largest symbols in the image (arm-none-eabi-nm --size-sort, bytes)"
  arm-none-eabi-nm -S --size-sort -C "$elf" | tail -15 | awk '
    function hex(s,   i, v) {
      v = 0; s = tolower(s)
      for (i = 1; i <= length(s); i++) v = v * 16 + index("0123456789abcdef", substr(s, i, 1)) - 1
      return v
    }
    { name = $4; for (i = 5; i <= NF; i++) name = name " " $i; printf "%8d %s %s\n", hex($2), $3, name }' | sort -rn
  echo
  echo "## No heap, no stdio (symbols that must not be in the image)"
  forbidden=$(arm-none-eabi-nm "$elf" | awk '{print $NF}' |
              grep -E '^(_?malloc|_malloc_r|_?free|_free_r|_?calloc|_calloc_r|_?realloc|_realloc_r|_sbrk|_sbrk_r|.*printf.*|fwrite|fputs|puts|fopen|__sinit|__sfp)$' || true)
  if [ -n "$forbidden" ]; then echo "FAILED: found $forbidden"; exit 1; fi
  echo "none of malloc/free/calloc/realloc/_sbrk/printf/fwrite/fopen/__sinit present"
  echo
  echo "## Instruction counts (qemu-system-arm -icount shift=0: 1 ns of virtual time per instruction, SysTick at 25 MHz)"
  calib_out=$("${qemu[@]}" -kernel "$calib" 2>&1)
  echo "$calib_out" | grep calibration
  expected=$(echo "$calib_out" | sed -n 's/.*expected=\([0-9]*\).*/\1/p')
  measured=$(echo "$calib_out" | sed -n 's/.*measured=\([0-9]*\).*/\1/p')
  scenario_out=$("${qemu[@]}" -kernel "$elf" 2>&1)
  echo "$scenario_out" | grep -E '^(scenario|cost)'
  echo "$scenario_out" | grep -q 'firmware_scenario: ok' || { echo "scenario run FAILED"; echo "$scenario_out"; exit 1; }
  if [ -z "$measured" ] || [ $((measured > expected ? measured - expected : expected - measured)) -gt $((expected / 100)) ]; then
    echo "calibration FAILED: measured ${measured:-nothing} for ${expected} instructions"
    exit 1
  fi
} 2>&1 | tee "$report"
exit "${PIPESTATUS[0]}"
