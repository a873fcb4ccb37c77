"""Builds the crop sets of learned VJTR, one .npz per scene.

  python3 -m objrecon_vjtr.build_dataset --scene DIR [--gt-dir GT] --out FILE.npz [--size 64]

--gt-dir: a folder of `objrecon gt-depth` output for a real scene; without it the scene must be
an `objrecon synth` recording (NNNNNN-depth-gt.png beside the frames)."""
import argparse
import json

from . import data


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", required=True)
    ap.add_argument("--gt-dir")
    ap.add_argument("--out", required=True)
    ap.add_argument("--size", type=int, default=64)
    ap.add_argument("--max-frames", type=int, default=0)
    a = ap.parse_args(argv)
    d = data.build_scene(a.scene, a.size, a.gt_dir, a.max_frames or None)
    data.save(a.out, d)
    print(json.dumps({"scene": a.scene, "crops": int(len(d["x"])), "target_cells": int(d["tmask"].sum())}))


if __name__ == "__main__":
    main()
