#!/usr/bin/env bash
# CI stage (.ci/run): builds the manual with warnings as errors (scripts/build-docs.sh), then opens
# its front page and one generated reference page in headless Chromium and checks that the
# screenshots are not blank: what a reader sees, not only that Sphinx exited 0.
#
#   bash scripts/ci-docs.sh [BUILD_DIR]     (default: build; writes BUILD_DIR/docs/screenshots/*.png)
#
# A page passes when its PNG has more than MIN_COLOURS distinct colours and more than MIN_INK_PCT
# percent of pixels that are not near-white (a blank, unstyled or error page has neither).
# Needs chromium (Debian) besides what build-docs.sh needs; python3 with the standard library only.
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-build}" && pwd)
bash "$src/scripts/build-docs.sh" "$build"

chromium=$(command -v chromium || command -v chromium-browser) || { echo "ci-docs.sh: chromium not found (Debian: chromium)" >&2; exit 2; }
shots=$build/docs/screenshots
rm -rf "$shots"
mkdir -p "$shots"
status=0
for page in index.html reference/commands/sweep.html; do
  html=$build/docs/html/$page
  [[ -f $html ]] || { echo "ci-docs.sh: no $html" >&2; exit 1; }
  png=$shots/${page//\//_}
  png=${png%.html}.png
  # --no-sandbox: CI runs as root; a fresh profile so no state of another run leaks in.
  timeout 120 "$chromium" --headless --no-sandbox --disable-gpu --hide-scrollbars \
    --user-data-dir="$shots/profile" --screenshot="$png" --window-size=1200,900 "file://$html" \
    >"$shots/chromium.log" 2>&1 || { cat "$shots/chromium.log" >&2; echo "ci-docs.sh: chromium failed on $page" >&2; exit 1; }
  python3 - "$png" "$page" <<'PY' || status=1
import struct, sys, zlib
MIN_COLOURS, MIN_INK_PCT = 300, 1.0
path, page = sys.argv[1], sys.argv[2]
data = open(path, "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
pos, idat, w = 8, b"", 0
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b"IHDR":
        w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
        assert depth == 8 and ctype in (2, 6), f"{path}: colour type {ctype}, depth {depth}"
        bpp = 3 if ctype == 2 else 4
    elif kind == b"IDAT":
        idat += body
    pos += 12 + n
raw, stride = zlib.decompress(idat), w * bpp
prev, colours, ink = bytearray(stride), set(), 0
for y in range(h):
    f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
    for i in range(stride):   # undo the PNG row filter
        a = line[i - bpp] if i >= bpp else 0
        b, c = prev[i], (prev[i - bpp] if i >= bpp else 0)
        if f == 1: line[i] = (line[i] + a) & 255
        elif f == 2: line[i] = (line[i] + b) & 255
        elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    for x in range(0, stride, bpp):
        px = bytes(line[x:x + 3])
        colours.add(px)
        ink += min(px) < 235
    prev = line
pct = 100.0 * ink / (w * h)
ok = len(colours) > MIN_COLOURS and pct > MIN_INK_PCT
print(f"ci-docs.sh: {page}: {w}x{h}, {len(colours)} colours, {pct:.1f} % non-white pixels: "
      f"{'ok' if ok else 'BLANK (needs > %d colours and > %.0f %%)' % (MIN_COLOURS, MIN_INK_PCT)}")
sys.exit(0 if ok else 1)
PY
done
rm -rf "$shots/profile"
exit $status
