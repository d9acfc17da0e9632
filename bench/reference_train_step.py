#!/usr/bin/python3
"""The reference's training step, for timing lcpr's against it in the same run on the same machine:
one triplet (6 negatives, 1 positive, 1 query: one batch of 8 frames, the reference's layout) in
train mode, TripletMarginLoss (margin 1), backward, torch.optim.Adam step (lr 1e-5, PyTorch's
default single-tensor implementation on CPU). The network is bench/reference_forward.py's, which
reproduces the parity fixtures (checked here before timing).

--channels-last and --autocast-bf16 time what PyTorch itself reaches with those two options, for
the comparison with lcpr's faster step (BENCHMARKS.md "Training step"); the reference runs neither.

Usage: reference_train_step.py --parity PARITY_DIR [--image-size 64x192] [--range-size 8x288]
       [--threads 2] [--iterations 6] [--warmup 2] [--channels-last] [--autocast-bf16]
Prints one line: min and median wall-clock seconds per step.
"""
import argparse
import json
import os
import sys
import time

import torch
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reference_forward import LCPR, parity_weights  # noqa: E402


def size(text):
    h, w = text.split("x")
    return int(h), int(w)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--parity", required=True)
    p.add_argument("--image-size", type=size, default=(64, 192))
    p.add_argument("--range-size", type=size, default=(8, 288))
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--iterations", type=int, default=6)
    p.add_argument("--warmup", type=int, default=2)
    p.add_argument("--channels-last", action="store_true")
    p.add_argument("--autocast-bf16", action="store_true")
    a = p.parse_args()
    torch.set_num_threads(a.threads)
    net = LCPR()
    cases = json.load(open(a.parity + "/cases.json"))["cases"]
    net.eval()
    with torch.inference_mode():
        c = cases[0]
        parity_weights(net, a.parity + "/init_plan.tsv", c["weight_seed"])
        torch.manual_seed(c["input_seed"])
        diff = (net(torch.randn(c["image_shape"]), torch.randn(c["lidar_shape"])) -
                torch.tensor(c["descriptor"])).abs().max().item()
    if diff > 1e-4:
        raise SystemExit("reference_train_step.py: the network is not the reference's (diff %.3g)" % diff)
    torch.manual_seed(1)
    for m in net.modules():  # a trainable start: the parity weights' BN statistics are arbitrary
        if isinstance(m, (torch.nn.BatchNorm1d, torch.nn.BatchNorm2d)):
            m.reset_parameters()
            m.reset_running_stats()
    net.train()
    (ih, iw), (rh, rw) = a.image_size, a.range_size
    images, lidar = torch.randn(8, 6, 3, ih, iw), torch.randn(8, 1, rh, rw)
    if a.channels_last:
        net = net.to(memory_format=torch.channels_last)
        lidar = lidar.contiguous(memory_format=torch.channels_last)
    opt = torch.optim.Adam(net.parameters(), lr=1e-5)

    def step():
        opt.zero_grad()
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=a.autocast_bf16):
            d = net(images, lidar).float()
        loss = F.triplet_margin_loss(d[7:8].expand(6, -1), d[6:7].expand(6, -1), d[:6], margin=1.0)
        loss.backward()
        opt.step()

    times = []
    for i in range(a.warmup + a.iterations):
        t0 = time.perf_counter()
        step()
        if i >= a.warmup:
            times.append(time.perf_counter() - t0)
    times.sort()
    mode = ("channels-last " if a.channels_last else "") + ("bf16 autocast " if a.autocast_bf16 else "")
    print("reference PyTorch %straining step, %dx%d / %dx%d, batch 8, %d threads: min %.3f s median %.3f s (%d steps)"
          % (mode, ih, iw, rh, rw, a.threads, times[0], times[len(times) // 2], len(times)))


if __name__ == "__main__":
    main()
