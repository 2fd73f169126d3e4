#!/bin/sh
# System libraries motive's viewer needs: libusb-1.0 (imported by open3d) and,
# for the real-window tests, Xvfb. Installs them with apt-get when running as
# root on a Debian-like system; otherwise prints one line per missing piece.
# Always exits 0: the core works without them, and the tests that need them
# skip with a reason.
need=""
ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0' || need="$need libusb-1.0-0"
command -v Xvfb >/dev/null 2>&1 || need="$need xvfb xauth"
[ -z "$need" ] && exit 0
if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
    echo "motive: installing system packages:$need"
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $need) >/dev/null 2>&1 \
        || echo "motive: could not install$need with apt-get; the viewer or its window tests will be unavailable"
else
    echo "motive: missing system packages:$need (install them with: sudo apt-get install -y --no-install-recommends$need); the viewer or its window tests will be unavailable"
fi
exit 0
