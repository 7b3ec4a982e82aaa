#!/usr/bin/python3
"""`stride-sim stepping-map` writes a real PNG of the COMAN decision map (Fig. 3).

Runs the tool for the paper's sector at delta = 0.10 m and at 0.108 m (above l_max - l_min),
decodes the PNG with the standard library (signature, IHDR, CRCs, zlib stream) and checks that
all four action colours cover part of the plane at 0.10 m, and that at 0.108 m the lateral axis
through the stance centre carries no two-step colour while at 0.10 m it does.
usage: stepping_map_png_test.py STRIDE_SIM OUT_DIR
"""
import os
import struct
import subprocess
import sys
import zlib

COLOURS = {(40, 90, 200): "c1", (200, 40, 40): "c2", (140, 190, 250): "c3", (250, 160, 60): "c4"}


def read_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG signature"
    pos, chunks = 8, {}
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + n]
        (crc,) = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])
        assert zlib.crc32(kind + body) == crc, f"bad CRC in {kind}"
        chunks.setdefault(kind, b"")
        chunks[kind] += body
        pos += 12 + n
    w, h, depth, colour = struct.unpack(">IIBB", chunks[b"IHDR"][:10])
    assert (depth, colour) == (8, 2), "expected 8-bit RGB"
    raw = zlib.decompress(chunks[b"IDAT"])
    assert len(raw) == h * (1 + 3 * w)
    rows = []
    for r in range(h):
        line = raw[r * (1 + 3 * w):(r + 1) * (1 + 3 * w)]
        assert line[0] == 0
        rows.append([tuple(line[1 + 3 * c:4 + 3 * c]) for c in range(w)])
    return w, h, rows


def run(exe, out, delta, n):
    subprocess.run([exe, "stepping-map", "--coman", "--delta", str(delta), "--pixels", str(n),
                    "--half", "1.0", "--out", out], check=True)
    return read_png(out)


def main():
    exe, out_dir = sys.argv[1], sys.argv[2]
    os.makedirs(out_dir, exist_ok=True)
    n = 101
    w, h, rows = run(exe, os.path.join(out_dir, "stepping_map_0.100.png"), 0.10, n)
    assert (w, h) == (n, n)
    seen = {COLOURS[p] for row in rows for p in row if p in COLOURS}
    assert seen == {"c1", "c2", "c3", "c4"}, f"actions on the map: {sorted(seen)}"
    # Row n // 2 is x = 0: the lateral axis; skip the centre, where single steps win.
    lateral = [rows[n // 2][c] for c in range(n) if abs(c - n // 2) > n // 4]
    assert any(COLOURS.get(p) in ("c3", "c4") for p in lateral), "no two steps at delta 0.10"
    _, _, rows = run(exe, os.path.join(out_dir, "stepping_map_0.108.png"), 0.108, n)
    lateral = [rows[n // 2][c] for c in range(n) if abs(c - n // 2) > n // 4]
    assert not any(COLOURS.get(p) in ("c3", "c4") for p in lateral), "two steps at delta 0.108"
    print("stepping map PNGs OK")


if __name__ == "__main__":
    main()
