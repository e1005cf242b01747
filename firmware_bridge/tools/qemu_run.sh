#!/usr/bin/env bash
# Runs a statically linked test binary inside a Debian kernel with vcan, booted in QEMU (TCG), and
# exits with the binary's exit status. A guest that never reports fails with status 125.
#
#   qemu_run.sh --kernel-dir DIR [--timeout S] [--smp N] [--file PATH]... [--host-calibrate]
#               [--direct] -- BINARY [ARGS...]
#
# --kernel-dir    output of fetch_guest_kernel.sh (vmlinuz + modules/); tools/setup.sh fills
#                 build/guest-kernel
# --file PATH     copied into the guest's working directory /data (basename kept)
# --host-calibrate  first runs `BINARY --calibrate` on the host and passes its time to the guest
#                 run as --host-calibration-ns, so the guest can report its slowdown
# --icount SHIFT  guest clock from the instruction count: 2^SHIFT ns per guest instruction
#                 (QEMU -icount shift=SHIFT,sleep=off), so the guest sees a CPU of fixed speed
#                 however slowly TCG emulates it; the guest's clock then runs slower than the wall
# --kvaser N      N emulated Kvaser PCI (SJA1000) controllers on one QEMU CAN bus: can0..can<N-1>
# --direct        no QEMU: run BINARY on this machine (a kernel with AF_CAN and vcan, as root)
set -euo pipefail

usage() { sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; }
kdir="" timeout_s=120 smp=1 direct=0 calibrate=0 icount="" kvaser=0 files=()
while (($#)); do
  case "$1" in
    --kernel-dir) kdir=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --smp) smp=$2; shift 2 ;;
    --icount) icount=$2; shift 2 ;;
    --kvaser) kvaser=$2; shift 2 ;;
    --file) files+=("$2"); shift 2 ;;
    --host-calibrate) calibrate=1; shift ;;
    --direct) direct=1; shift ;;
    -h|--help) usage; exit 0 ;;
    --) shift; break ;;
    *) echo "qemu_run: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
(($#)) || { echo "qemu_run: no binary given (see --help)" >&2; exit 2; }
bin=$(readlink -f "$1"); shift
[[ -x "$bin" ]] || { echo "qemu_run: $bin is not an executable" >&2; exit 2; }

tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
root=$tmp/root
mkdir -p "$root"/{bin,lib/modules,data,proc,sys,dev,tmp}
for f in "${files[@]}"; do cp "$f" "$root/data/"; done

extra=()
if ((calibrate)); then
  out=$(cd "$root/data" && "$bin" --calibrate) || { echo "qemu_run: $bin --calibrate failed" >&2; exit 2; }
  cal=$(sed -n 's/^CALIBRATION_NS=//p' <<<"$out")
  [[ -n "$cal" ]] || { echo "qemu_run: $bin --calibrate printed no CALIBRATION_NS" >&2; exit 2; }
  echo "qemu_run: host calibration workload ${cal} ns"
  extra+=(--host-calibration-ns "$cal")
fi

if ((direct)); then
  cd "$root/data"
  "$bin" "$@" "${extra[@]}"
  exit $?
fi

if [[ ! -f "$kdir/vmlinuz" || ! -d "$kdir/modules" ]]; then
  echo "qemu_run: guest kernel not found in '$kdir': run tools/setup.sh (it calls firmware_bridge/tools/fetch_guest_kernel.sh)" >&2
  exit 1
fi
command -v qemu-system-x86_64 >/dev/null || { echo "qemu_run: qemu-system-x86_64 missing (apt-get install qemu-system-x86)" >&2; exit 1; }
busybox=$(command -v busybox || true)
[[ -n "$busybox" ]] && file -L "$busybox" 2>/dev/null | grep -q 'statically linked' || busybox=/bin/busybox
[[ -x "$busybox" ]] || { echo "qemu_run: static busybox missing (apt-get install busybox-static)" >&2; exit 1; }

cp "$busybox" "$root/bin/busybox"
cp "$kdir"/modules/*.ko "$root/lib/modules/"
cp "$bin" "$root/bin/test"
quoted=""
for a in "$@" "${extra[@]}"; do quoted+=" '${a//\'/\'\\\'\'}'"; done
cat > "$root/init" <<INIT
#!/bin/busybox sh
/bin/busybox --install -s /bin
export PATH=/bin
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
for m in can-dev vcan can can-raw $( ((kvaser)) && echo sja1000 kvaser_pci); do insmod /lib/modules/\$m.ko || echo "GUEST_ERROR insmod \$m"; done
cd /data
echo "GUEST_START uptime \$(cut -d' ' -f1 /proc/uptime) s"
/bin/test$quoted
rc=\$?
echo "GUEST_END uptime \$(cut -d' ' -f1 /proc/uptime) s"
echo "GUEST_RC=\$rc"
poweroff -f
INIT
chmod +x "$root/init"
(cd "$root" && find . | cpio -H newc -o --quiet | gzip -1) > "$tmp/initramfs.cpio.gz"

log=$tmp/console.log
start=$(date +%s.%N)
set +e
can_opt=()
if ((kvaser)); then
  can_opt=(-object can-bus,id=canbus0)
  for ((i = 0; i < kvaser; ++i)); do can_opt+=(-device kvaser_pci,canbus=canbus0); done
fi
icount_opt=()
[[ -n "$icount" ]] && icount_opt=(-icount "shift=$icount,sleep=off")
timeout "$timeout_s" qemu-system-x86_64 -accel tcg "${icount_opt[@]}" "${can_opt[@]}" -cpu max -m 512 -smp "$smp" -nographic -no-reboot -nic none \
  -kernel "$kdir/vmlinuz" -initrd "$tmp/initramfs.cpio.gz" \
  -append 'console=ttyS0 quiet loglevel=3 panic=-1 rdinit=/init' </dev/null 2>&1 |
  while IFS= read -r line; do
    printf '%s\n' "$line"
    printf '%s\n' "$line" >> "$log"
    case "$line" in
      *GUEST_START*|*GUEST_END*) echo "$(date +%s.%N) $(sed 's/.*GUEST_[A-Z]* uptime \([0-9.]*\) s.*/\1/' <<<"$line")" >> "$tmp/marks" ;;
    esac
  done
qrc=${PIPESTATUS[0]}
set -e
end=$(date +%s.%N)
echo "qemu_run: wall time $(awk -v a="$start" -v b="$end" 'BEGIN{printf "%.2f", b - a}') s (qemu status $qrc)"
if [[ -f "$tmp/marks" ]] && (( $(wc -l < "$tmp/marks") == 2 )); then
  # Wall time between the two marks against the guest's own uptime between them.
  awk 'NR==1 {w0=$1; g0=$2} NR==2 {w1=$1; g1=$2}
       END {printf "qemu_run: test ran %.2f s wall, %.2f s guest clock: guest clock runs %.2fx slower than the wall\n",
            w1-w0, g1-g0, (w1-w0)/(g1-g0)}' "$tmp/marks"
fi
rc=$(sed -n 's/^GUEST_RC=\([0-9]*\).*/\1/p' "$log" | tail -n 1)
if [[ -z "$rc" ]]; then
  if ((qrc == 124)); then echo "qemu_run: FAIL: guest never reported within ${timeout_s} s (timeout)" >&2
  else echo "qemu_run: FAIL: guest never reported (boot failure or crash; qemu status $qrc)" >&2; fi
  exit 125
fi
exit "$rc"
