#!/usr/bin/env python3
"""Rewrites an 8-bit, non-interlaced PNG as mavguide writes it (RGBA, fully opaque) losslessly
and smaller: RGB, no row filter, zlib level 9. The pixels are unchanged (checked). For pictures
committed under docs/img/, e.g.

    mavguide analyze loops --plot docs/img/loops.png --size 1200x1440
    python3 scripts/recompress-png.py docs/img/loops.png

Standard library only.
"""
import struct
import sys
import zlib


def chunks(data):
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    i = 8
    while i < len(data):
        (n,) = struct.unpack(">I", data[i : i + 4])
        yield data[i + 4 : i + 8], data[i + 8 : i + 8 + n]
        i += 12 + n


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else (b if pb <= pc else c)


def decode(data):
    """(width, height, bytes per pixel, rows of raw pixel bytes)."""
    idat = b""
    for kind, body in chunks(data):
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and colour in (2, 6) and interlace == 0, "unsupported PNG"
        elif kind == b"IDAT":
            idat += body
    bpp = 4 if colour == 6 else 3
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, prev, pos = [], bytearray(stride), 0
    for _ in range(height):
        f, line = raw[pos], bytearray(raw[pos + 1 : pos + 1 + stride])
        pos += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            line[x] = (line[x] + (0, a, b, (a + b) >> 1, paeth(a, b, c))[f]) & 255
        rows.append(bytes(line))
        prev = line
    return width, height, bpp, rows


def rgb_rows(bpp, rows):
    if bpp == 3:
        return rows
    out = []
    for r in rows:
        assert all(v == 255 for v in r[3::4]), "the picture has transparent pixels"
        out.append(b"".join(r[x : x + 3] for x in range(0, len(r), 4)))
    return out


def encode(width, height, rows):
    def chunk(kind, body):
        crc = zlib.crc32(kind + body) & 0xFFFFFFFF
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", crc)

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    idat = zlib.compress(b"".join(b"\0" + r for r in rows), 9)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")


def main(path):
    data = open(path, "rb").read()
    width, height, bpp, rows = decode(data)
    rgb = rgb_rows(bpp, rows)
    out = encode(width, height, rgb)
    assert decode(out)[3] == rgb, "round trip changed the pixels"
    open(path, "wb").write(out)
    print(f"{path}: {len(data)} -> {len(out)} bytes, pixels unchanged")


if __name__ == "__main__":
    for p in sys.argv[1:]:
        main(p)
