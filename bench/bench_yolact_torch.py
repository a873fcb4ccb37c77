#!/usr/bin/env python3
"""The other runtime candidate, and models for bench_yolact.

    /usr/bin/python3 bench/bench_yolact_torch.py export --out DIR   # random-weight light + R-101 .yolact files
    /usr/bin/python3 bench/bench_yolact_torch.py time [--threads N] [--runs R] [--only light|resnet101]

`export` writes DIR/light-random.yolact (yolact_plus_resnet18_light) and DIR/r101-550-random.yolact
(yolact_plus_resnet101, 550x550) for bench_yolact (OBJRECON_YOLACT_MODEL / OBJRECON_YOLACT_R101).
`time` runs the same networks in PyTorch 1.13 (python3-torch: the libtorch 1.13 runtime), eager
and as a frozen TorchScript trace (what a C++ libtorch program would load), on one random input,
and prints the median and minimum forward time and the process CPU time per forward in ms
(all threads; on a shared machine the CPU time estimates the unloaded single-thread time).
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "training"))

import torch  # noqa: E402

from objrecon_yolact import export  # noqa: E402
from objrecon_yolact.model import build_model  # noqa: E402

NETS = {"light": ("yolact_plus_resnet18_light", "light-random.yolact"),
        "resnet101": ("yolact_plus_resnet101", "r101-550-random.yolact")}


class Outputs(torch.nn.Module):
    """The four graph outputs as a tuple (traceable)."""

    def __init__(self, net):
        super().__init__()
        self.net = net

    def forward(self, x):
        o = self.net(x)
        return o["loc"], o["conf"], o["mask"], o["proto"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("what", choices=["export", "time"])
    ap.add_argument("--out", default=".")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--runs", type=int, default=15)
    ap.add_argument("--only", choices=list(NETS), default=None)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    for key, (config, file) in NETS.items():
        if a.only and key != a.only:
            continue
        torch.manual_seed(0)
        net = build_model(config).eval()
        if a.what == "export":
            os.makedirs(a.out, exist_ok=True)
            export.export_model(net, os.path.join(a.out, file), {"weights": "random (benchmark)"})
            print("wrote", os.path.join(a.out, file), flush=True)
            continue
        s = net.cfg.input_size
        x = torch.randn(1, 3, s, s)
        with torch.no_grad():
            eager = Outputs(net).eval()
            traced = torch.jit.freeze(torch.jit.trace(eager, x, check_trace=False))
            for label, f in (("eager", eager), ("torchscript", traced)):
                for _ in range(3):
                    f(x)
                t = []
                c0 = time.process_time()
                for _ in range(a.runs):
                    t0 = time.perf_counter()
                    f(x)
                    t.append(1000 * (time.perf_counter() - t0))
                cpu = 1000 * (time.process_time() - c0) / a.runs
                t.sort()
                print(f"{config} {s}x{s} {label}, {a.threads} threads: median {t[len(t) // 2]:.1f} ms, "
                      f"min {t[0]:.1f} ms, process CPU {cpu:.1f} ms per run ({a.runs} runs)", flush=True)


if __name__ == "__main__":
    main()
