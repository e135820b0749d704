#!/usr/bin/env python3
"""Writes the binary bad inputs of this folder (PNG, EXR, OBJ), each well under 10 KB.

Run it from anywhere: python3 make_bad_files.py. The files are committed; this script says how each
one was made, and regenerates them byte for byte. EXPECTED.tsv says how cgpipe must end on each.
"""
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def write(name, data):
    assert len(data) < 10 * 1024, name
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(data)


# ---- PNG ----------------------------------------------------------------------------------------
def chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)


def png(width, height, rows=None, bit_depth=8, colour_type=2):
    """An RGB8 PNG; `rows` (raw scanlines with filter bytes) default to a gradient."""
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0)
    if rows is None:
        rows = b"".join(b"\0" + bytes((x * 16 + y) & 255 for x in range(width) for _ in range(3)) for y in range(height))
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")


good = png(16, 16)
write("png_ok_16x16.png", good)
write("png_1x1.png", png(1, 1))
write("png_truncated.png", good[: len(good) // 2])  # ends inside IDAT
corrupt = bytearray(good)
idat = corrupt.find(b"IDAT")
for i in range(idat + 8, idat + 40):  # zlib stream garbled (the chunk CRC no longer matches either)
    corrupt[i] ^= 0x5A
write("png_corrupt_idat.png", bytes(corrupt))
write("png_bad_signature.png", b"this is not a PNG file\n")
write("png_empty.png", b"")
# Headers claiming huge images, with one tiny (valid) IDAT: refused from the header, before any
# pixel is allocated (100000 x 100000 RGB8 would be 30 GB).
write("png_header_100000x100000.png", png(100000, 100000, rows=b"\0" * 301))
write("png_header_20000x1.png", png(20000, 1, rows=b"\0" * 60001))  # wider than a texture (16384)
# A 16-bit PGM 5888882 x 2 (fewer pixels than the limit, far wider than a side may be): found by
# fuzz_image, where OpenImageIO then asked for over 2 GiB. Refused from the header.
write("pgm_header_5888882x2.ppm", b"P5\n5888882 2\n552\n\xf9\x32\x0a\x35\x35\x32\x0a\xf9\xc3\x54\xca\x00\x00\xf6\xe5")


# ---- OpenEXR (scanline, uncompressed, FLOAT channels) --------------------------------------------
def attr(name, kind, value):
    return name + b"\0" + kind + b"\0" + struct.pack("<i", len(value)) + value


def exr(width, height, channels=(b"B", b"G", b"R"), data_window=None, lines=True, tile=None):
    x0, y0, x1, y1 = data_window or (0, 0, width - 1, height - 1)
    chlist = b"".join(c + b"\0" + struct.pack("<iBBBBii", 2, 0, 0, 0, 0, 1, 1) for c in channels) + b"\0"
    header = b"\x76\x2f\x31\x01" + struct.pack("<i", 2 | (0x200 if tile else 0))
    header += attr(b"channels", b"chlist", chlist)
    header += attr(b"compression", b"compression", b"\0")
    header += attr(b"dataWindow", b"box2i", struct.pack("<iiii", x0, y0, x1, y1))
    header += attr(b"displayWindow", b"box2i", struct.pack("<iiii", x0, y0, x1, y1))
    header += attr(b"lineOrder", b"lineOrder", b"\0")
    header += attr(b"pixelAspectRatio", b"float", struct.pack("<f", 1.0))
    header += attr(b"screenWindowCenter", b"v2f", struct.pack("<ff", 0, 0))
    header += attr(b"screenWindowWidth", b"float", struct.pack("<f", 1.0))
    if tile:  # one level, tiles of tile x tile pixels
        header += attr(b"tiles", b"tiledesc", struct.pack("<IIB", tile, tile, 0))
    header += b"\0"
    if not lines:
        return header
    w, h = x1 - x0 + 1, y1 - y0 + 1
    line_bytes = w * 4 * len(channels)
    table_end = len(header) + 8 * h
    offsets = b"".join(struct.pack("<Q", table_end + y * (8 + line_bytes)) for y in range(h))
    body = b"".join(struct.pack("<ii", y0 + y, line_bytes) + struct.pack("<f", 0.5) * (w * len(channels)) for y in range(h))
    return header + offsets + body


good = exr(8, 8)
write("exr_ok_8x8.exr", good)
write("exr_1x1.exr", exr(1, 1))
write("exr_truncated.exr", good[: len(good) - 300])  # the last scanlines are missing
bad = bytearray(good)
bad[8:16] = b"\xff" * 8  # the first attribute's name runs into garbage
write("exr_corrupt_header.exr", bytes(bad))
write("exr_bad_magic.exr", b"\x76\x2f\x31\x02" + good[4:64])
write("exr_header_only.exr", exr(8, 8, lines=False))  # no offset table, no pixels
# A header claiming 100000 x 100000 with no pixel data: refused from the header.
write("exr_header_100000x100000.exr", exr(100000, 100000, lines=False))
# The same in 4096 x 4096 tiles: a complete header and offset table (25 x 25 entries, all pointing
# at one empty tile), so OpenEXR opens it and cgpipe's own check refuses it.
tiled = exr(100000, 100000, lines=False, tile=4096)
tile_at = len(tiled) + 8 * 625
write("exr_tiled_header_100000x100000.exr",
      tiled + struct.pack("<Q", tile_at) * 625 + struct.pack("<iiiii", 0, 0, 0, 0, 16) + b"\0" * 16)
write("exr_inverted_window.exr", exr(8, 8, data_window=(5, 5, 0, 0), lines=False))  # x1 < x0

# ---- OBJ ----------------------------------------------------------------------------------------
write("mesh_nan.obj", b"v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n")
write("mesh_inf.obj", b"v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n")
write("mesh_bad_index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
write("mesh_zero_index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n")
write("mesh_no_faces.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n")
write("mesh_unknown_statement.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nfrobnicate 1 2 3\nf 1 2 3\n")
write("mesh_binary.obj", bytes(range(256)) * 4)
write("mesh_huge_index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999999\n")
