"""The ``.yolact`` container (docs/yolact.md "Model file"): read, write, validate.

    magic "ORYOLACT" | u32 version = 1 | u32 J | J bytes JSON | u64 A | A bytes main ONNX
    | u64 B | B bytes mask-IoU ONNX (B may be 0)          (little-endian, nothing after)
"""

from __future__ import annotations

import json
import os
import struct
import tempfile
from dataclasses import dataclass
from typing import Optional

MAGIC = b"ORYOLACT"
VERSION = 1
MAX_JSON = 1 << 20
MAX_ONNX = 512 << 20


class ModelFileError(ValueError):
    pass


@dataclass
class ModelFile:
    meta: dict
    main_onnx: bytes
    maskiou_onnx: bytes = b""


def dumps(mf: ModelFile) -> bytes:
    js = json.dumps(mf.meta, indent=1, sort_keys=False).encode("utf-8")
    if not 1 <= len(js) <= MAX_JSON:
        raise ModelFileError(f"JSON metadata of {len(js)} bytes (1 .. {MAX_JSON})")
    if not 1 <= len(mf.main_onnx) <= MAX_ONNX:
        raise ModelFileError(f"main graph of {len(mf.main_onnx)} bytes (1 .. {MAX_ONNX})")
    if len(mf.maskiou_onnx) > MAX_ONNX:
        raise ModelFileError("mask-IoU graph too large")
    return b"".join([MAGIC, struct.pack("<II", VERSION, len(js)), js,
                     struct.pack("<Q", len(mf.main_onnx)), mf.main_onnx,
                     struct.pack("<Q", len(mf.maskiou_onnx)), mf.maskiou_onnx])


def loads(data: bytes, what: str = "model") -> ModelFile:
    def need(pos, n, part):
        if pos + n > len(data):
            raise ModelFileError(f"{what}: truncated ({part})")
    need(0, 16, "header")
    if data[:8] != MAGIC:
        raise ModelFileError(f"{what}: bad magic (not an objrecon .yolact file)")
    version, j = struct.unpack_from("<II", data, 8)
    if version != VERSION:
        raise ModelFileError(f"{what}: unsupported version {version}")
    if not 1 <= j <= MAX_JSON:
        raise ModelFileError(f"{what}: bad metadata length {j}")
    need(16, j, "metadata")
    try:
        meta = json.loads(data[16:16 + j].decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ModelFileError(f"{what}: bad JSON metadata ({e})") from None
    if not isinstance(meta, dict):
        raise ModelFileError(f"{what}: metadata is not a JSON object")
    pos = 16 + j
    need(pos, 8, "main graph length")
    (a,) = struct.unpack_from("<Q", data, pos)
    pos += 8
    if not 1 <= a <= MAX_ONNX:
        raise ModelFileError(f"{what}: bad main graph length {a}")
    need(pos, a, "main graph")
    main = data[pos:pos + a]
    pos += a
    need(pos, 8, "mask-IoU graph length")
    (b,) = struct.unpack_from("<Q", data, pos)
    pos += 8
    if b > MAX_ONNX:
        raise ModelFileError(f"{what}: bad mask-IoU graph length {b}")
    need(pos, b, "mask-IoU graph")
    mi = data[pos:pos + b]
    pos += b
    if pos != len(data):
        raise ModelFileError(f"{what}: {len(data) - pos} trailing bytes")
    mf = ModelFile(meta, main, mi)
    validate_meta(meta, what)
    return mf


def validate_meta(meta: dict, what: str = "model"):
    req = ["format", "version", "config", "num_classes", "class_names", "class_ids",
           "input_width", "input_height", "mean_bgr", "std_bgr", "priors", "variances",
           "mask_dim", "proto_height", "proto_width", "nms", "rescore_mask"]
    miss = [k for k in req if k not in meta]
    if miss:
        raise ModelFileError(f"{what}: metadata lacks {', '.join(miss)}")
    if meta["format"] != "objrecon-yolact":
        raise ModelFileError(f"{what}: format {meta['format']!r}")
    n = meta["num_classes"]
    if len(meta["class_names"]) != n - 1 or len(meta["class_ids"]) != n - 1:
        raise ModelFileError(f"{what}: {len(meta['class_names'])} names / "
                             f"{len(meta['class_ids'])} ids for num_classes={n}")


def save(path: str, mf: ModelFile):
    """Atomic write (temporary file in the same folder, then rename)."""
    blob = dumps(mf)
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".yolact", dir=d)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(blob)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def load(path: str) -> ModelFile:
    with open(path, "rb") as f:
        return loads(f.read(), path)
