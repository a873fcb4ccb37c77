"""The `.vjtr` model file (docs/vjtr-learned.md "Model file"):

    magic "ORVJTR\\0\\0" | u32 version = 1 | u32 J | J bytes JSON | u64 A | A bytes ONNX
    (little-endian, nothing after). The ONNX graph maps "input" (B, C, N, N) to "output"
    (B, 2, N, N)."""
import json
import os
import struct
import tempfile

MAGIC = b"ORVJTR\0\0"
VERSION = 1
MAX_JSON = 1 << 20
MAX_ONNX = 256 << 20


class ModelFileError(ValueError):
    pass


def dumps(meta: dict, onnx_bytes: bytes) -> bytes:
    js = json.dumps(meta, indent=1).encode("utf-8")
    if not 1 <= len(onnx_bytes) <= MAX_ONNX:
        raise ModelFileError("bad ONNX size")
    return b"".join([MAGIC, struct.pack("<II", VERSION, len(js)), js, struct.pack("<Q", len(onnx_bytes)), onnx_bytes])


def loads(b: bytes, what="model"):
    if len(b) < 16 or b[:8] != MAGIC:
        raise ModelFileError(f"{what}: not an objrecon .vjtr file")
    version, j = struct.unpack_from("<II", b, 8)
    if version != VERSION:
        raise ModelFileError(f"{what}: unsupported version {version}")
    if not 1 <= j <= MAX_JSON or 16 + j + 8 > len(b):
        raise ModelFileError(f"{what}: truncated (metadata)")
    meta = json.loads(b[16:16 + j].decode("utf-8"))
    (a,) = struct.unpack_from("<Q", b, 16 + j)
    pos = 16 + j + 8
    if not 1 <= a <= MAX_ONNX or pos + a != len(b):
        raise ModelFileError(f"{what}: truncated or trailing bytes (graph)")
    return meta, b[pos:pos + a]


def write(path: str, meta: dict, onnx_bytes: bytes):
    blob = dumps(meta, onnx_bytes)
    d = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=d, prefix=".vjtr-")
    with os.fdopen(fd, "wb") as f:
        f.write(blob)
    os.replace(tmp, path)
