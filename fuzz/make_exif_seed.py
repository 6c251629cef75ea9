#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
# Writes the seeds of fuzz_exif (fuzz/corpus/fuzz_exif/): tiny JPEGs of
# markers only (no pixels: the reader never decodes), with an EXIF APP1
# (make, model, focal length, EXIF size, date, GPS) and an XMP APP1 (DJI
# gimbal and flight angles, Pix4D camera angles).
#   fuzz/make_exif_seed.py fuzz/corpus/fuzz_exif
import struct
import sys


def ifd(entries, next_offset, base):
    """One little-endian TIFF IFD at offset `base`; entries are
    (tag, type, count, bytes). Values longer than 4 bytes follow the IFD."""
    n = len(entries)
    data_offset = base + 2 + 12 * n + 4
    head = struct.pack("<H", n)
    tail = b""
    for tag, typ, count, value in entries:
        if len(value) <= 4:
            head += struct.pack("<HHI", tag, typ, count) + value.ljust(4, b"\0")
        else:
            head += struct.pack("<HHII", tag, typ, count, data_offset + len(tail))
            tail += value + (b"\0" if len(value) % 2 else b"")
    return head + struct.pack("<I", next_offset) + tail


def ascii(s):
    b = s.encode() + b"\0"
    return (2, len(b), b)


def rationals(*pairs):
    return (5, len(pairs), b"".join(struct.pack("<II", a, b) for a, b in pairs))


def exif_app1(make, model):
    # IFD0 at 8: Make, Model, ExifIFD pointer, GPS pointer; sizes fixed below.
    def ifd0(exif_at, gps_at):
        return ifd([(0x010F,) + ascii(make), (0x0110,) + ascii(model),
                    (0x8769, 4, 1, struct.pack("<I", exif_at)),
                    (0x8825, 4, 1, struct.pack("<I", gps_at))], 0, 8)
    size0 = len(ifd0(0, 0))
    exif_entries = [(0x9003,) + ascii("2024:05:01 10:20:30"),
                    (0x920A,) + rationals((88, 10)),
                    (0xA002, 4, 1, struct.pack("<I", 4000)),
                    (0xA003, 4, 1, struct.pack("<I", 3000))]
    exif_at = 8 + size0
    exif = ifd(exif_entries, 0, exif_at)
    gps_at = exif_at + len(exif)
    gps = ifd([(0x0001,) + ascii("N"), (0x0002,) + rationals((48, 1), (7, 1), (3000, 100)),
               (0x0003,) + ascii("E"), (0x0004,) + rationals((9, 1), (1, 1), (1500, 100)),
               (0x0005, 1, 1, b"\0"), (0x0006,) + rationals((51234, 100))], 0, gps_at)
    tiff = b"II*\0" + struct.pack("<I", 8) + ifd0(exif_at, gps_at) + exif + gps
    body = b"Exif\0\0" + tiff
    return b"\xFF\xE1" + struct.pack(">H", len(body) + 2) + body


def xmp_app1(attributes):
    packet = ('<?xpacket begin="\xef\xbb\xbf" id="W5M0MpCehiHzreSzNTczkc9d"?>'
              '<x:xmpmeta xmlns:x="adobe:ns:meta/"><rdf:RDF '
              'xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">'
              '<rdf:Description rdf:about=""'
              ' xmlns:drone-dji="http://www.dji.com/drone-dji/1.0/"'
              ' xmlns:Camera="http://pix4d.com/camera/1.0/"' + attributes +
              '/></rdf:RDF></x:xmpmeta><?xpacket end="w"?>').encode("latin-1")
    body = b"http://ns.adobe.com/xap/1.0/\0" + packet
    return b"\xFF\xE1" + struct.pack(">H", len(body) + 2) + body


SOF0 = b"\xFF\xC0" + struct.pack(">HBHHB", 11, 8, 30, 40, 1) + b"\x01\x11\x00"


def write(path, *segments):
    with open(path, "wb") as f:
        f.write(b"\xFF\xD8" + b"".join(segments) + b"\xFF\xD9")


out = sys.argv[1]
write(out + "/dji.jpg", exif_app1("DJI", "FC6310"), xmp_app1(
    ' drone-dji:GimbalRollDegree="+0.00" drone-dji:GimbalPitchDegree="-90.00"'
    ' drone-dji:GimbalYawDegree="+12.30" drone-dji:FlightRollDegree="+1.00"'
    ' drone-dji:FlightPitchDegree="-2.00" drone-dji:FlightYawDegree="+11.00"'
    ' drone-dji:RelativeAltitude="+80.10" drone-dji:AbsoluteAltitude="+512.3"'), SOF0)
write(out + "/pix4d.jpg", exif_app1("Parrot", "Sequoia"), xmp_app1(
    ' Camera:Roll="1.5" Camera:Pitch="-2.0" Camera:Yaw="45.0"'
    ' Camera:LineReadoutTime="47500"'), SOF0)
