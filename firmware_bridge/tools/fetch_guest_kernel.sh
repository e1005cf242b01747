#!/usr/bin/env bash
# Fetches the Debian 6.1 kernel and the six CAN modules the socket-level tests boot in QEMU.
#
#   firmware_bridge/tools/fetch_guest_kernel.sh <out_dir>
#
# The kernel comes only from the Debian package the distribution's linux-image-amd64 depends on
# (apt-get download; nothing is installed). The extracted files are cached in <out_dir>:
#   <out_dir>/vmlinuz, <out_dir>/modules/*.ko, <out_dir>/VERSION
# Idempotent: exits at once when <out_dir>/VERSION names the current package.
set -euo pipefail

out=${1:?usage: fetch_guest_kernel.sh <out_dir>}
mkdir -p "$out"
out=$(cd "$out" && pwd)

pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/ {print $2; exit}')
if [[ -z "$pkg" ]]; then
  echo "fetch_guest_kernel: cannot resolve the kernel package (apt-cache depends linux-image-amd64 gave nothing; run apt-get update)" >&2
  exit 1
fi
if [[ -f "$out/VERSION" && "$(cat "$out/VERSION")" == "$pkg" && -f "$out/vmlinuz" ]]; then
  echo "fetch_guest_kernel: $pkg already in $out"
  exit 0
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sandbox=()
[[ $(id -u) -eq 0 ]] && sandbox=(-o APT::Sandbox::User=root)  # _apt cannot write into our temp dir
(cd "$tmp" && apt-get download "${sandbox[@]}" "$pkg" >/dev/null)
deb=$(ls "$tmp"/*.deb)
dpkg -x "$deb" "$tmp/root"
kver=${pkg#linux-image-}
kdir="$tmp/root/lib/modules/$kver/kernel"
mkdir -p "$out/modules"
cp "$tmp/root/boot/vmlinuz-$kver" "$out/vmlinuz"
# Load order (no modules.dep in the .deb): can-dev, vcan, can, can-raw, sja1000, kvaser_pci.
for m in drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko net/can/can.ko net/can/can-raw.ko \
         drivers/net/can/sja1000/sja1000.ko drivers/net/can/sja1000/kvaser_pci.ko; do
  if [[ ! -f "$kdir/$m" ]]; then
    echo "fetch_guest_kernel: $pkg has no $m" >&2
    exit 1
  fi
  cp "$kdir/$m" "$out/modules/"
done
echo "$pkg" > "$out/VERSION"
echo "fetch_guest_kernel: $pkg -> $out"
