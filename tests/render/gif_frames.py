"""Reads an animated GIF's structure (no image decoding): the screen size,
whether it loops, and per frame its delay and size. Prints them as JSON.
Usage: gif_frames.py FILE"""
import json
import struct
import sys


def sub_blocks(b, i):
    """The concatenated data sub-blocks starting at i, and the index after them."""
    data = b""
    while True:
        n = b[i]
        i += 1
        if n == 0:
            return data, i
        data += b[i:i + n]
        i += n


b = open(sys.argv[1], "rb").read()
assert b[:6] in (b"GIF89a", b"GIF87a"), b[:6]
width, height, flags = struct.unpack("<HHB", b[6:11])
i = 13
if flags & 0x80:
    i += 3 * (2 ** ((flags & 7) + 1))
frames, loops, delay = [], False, None
while True:
    kind = b[i]
    if kind == 0x3B:  # trailer
        break
    if kind == 0x21:  # extension
        label = b[i + 1]
        data, i = sub_blocks(b, i + 2)
        if label == 0xF9:
            delay = struct.unpack("<H", data[1:3])[0]
        elif label == 0xFF and data[:11] == b"NETSCAPE2.0":
            loops = True
        continue
    assert kind == 0x2C, (hex(kind), i)  # image descriptor
    x, y, w, h, f = struct.unpack("<HHHHB", b[i + 1:i + 10])
    i += 10
    if f & 0x80:
        i += 3 * (2 ** ((f & 7) + 1))
    i += 1  # LZW minimum code size
    _, i = sub_blocks(b, i)
    frames.append({"x": x, "y": y, "width": w, "height": h, "delay": delay})
    delay = None
print(json.dumps({"width": width, "height": height, "loops": loops, "frames": frames}))
