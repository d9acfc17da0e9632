#!/usr/bin/python3
"""The LCPR network as the reference PyTorch code computes it, for timing lcpr against it in the
same run on the same machine. Written from docs/PROTOCOL.md "Network" (torchvision's ResNet-18
blocks, nn.Linear attention, the NetVLAD of PointNetVLAD); it must give the parity fixtures'
descriptors (the reference's own output) before it times anything, so that what is timed is
the reference's arithmetic.

Usage: reference_forward.py --parity PARITY_DIR [--threads 2] [--iterations 10] [--warmup 3]
Prints the parity check, then one line: min and median wall-clock ms of the paper-size forward
(batch 1, torch.inference_mode). Set MALLOC_MMAP_THRESHOLD_=1073741824 and
MALLOC_TRIM_THRESHOLD_=18446744073709551615 (no trimming) in the environment for the allocator
settings lcpr's programs use (bench/reference_vs_lcpr.sh, docs/PLATFORM.md "Allocator").
"""
import argparse
import json
import math
import time

import torch
import torch.nn as nn
import torch.nn.functional as F
from torchvision.models.resnet import BasicBlock


def resnet_layer(inplanes, planes, stride):
    down = None
    if stride != 1 or inplanes != planes:
        down = nn.Sequential(nn.Conv2d(inplanes, planes, 1, stride, bias=False), nn.BatchNorm2d(planes))
    return nn.Sequential(BasicBlock(inplanes, planes, stride, down), BasicBlock(planes, planes))


class VertConv(nn.Module):
    def __init__(self, cin, mid, cout):
        super().__init__()
        self.input_conv = nn.Sequential(nn.Conv2d(cin, cin, 1), nn.Sigmoid(), nn.Conv2d(cin, cin, 1))
        self.reduce_conv = nn.Sequential(nn.Conv1d(cin, mid, 1, bias=False), nn.BatchNorm1d(mid), nn.ReLU(True))
        self.conv = nn.Sequential(nn.Conv1d(mid, mid, 3, padding=1, bias=False), nn.BatchNorm1d(mid), nn.ReLU(True),
                                  nn.Conv1d(mid, mid, 3, padding=1, bias=False), nn.BatchNorm1d(mid), nn.ReLU(True))
        self.out_conv = nn.Sequential(nn.Conv1d(mid, cout, 1), nn.BatchNorm1d(cout), nn.ReLU(True))

    def forward(self, x):  # B x C x H x W -> B x out x W
        x = self.input_conv(x).max(2)[0]
        x = self.reduce_conv(x)
        x = self.conv(x) + x
        return self.out_conv(x)


class MultiHeadAttention(nn.Module):
    def __init__(self, d_model, heads):
        super().__init__()
        self.heads = heads
        self.w_q, self.w_k, self.w_v, self.w_concat = (nn.Linear(d_model, d_model) for _ in range(4))

    def forward(self, x):  # B x L x C
        b, length, c = x.shape
        q, k, v = (w(x).view(b, length, self.heads, c // self.heads).transpose(1, 2)
                   for w in (self.w_q, self.w_k, self.w_v))
        score = torch.softmax(q @ k.transpose(2, 3) / math.sqrt(c // self.heads), dim=-1)
        return self.w_concat((score @ v).transpose(1, 2).reshape(b, length, c))


def panorama(x, cams=6):  # B*6 x C x H x W -> B x C x H x 6W
    bn, c, h, w = x.shape
    return x.view(bn // cams, cams, c, h, w).permute(0, 2, 3, 1, 4).reshape(bn // cams, c, h, cams * w)


def cameras(x, cams=6):  # B x C x H x 6W -> B*6 x C x H x W
    b, c, h, w6 = x.shape
    return x.view(b, c, h, cams, w6 // cams).permute(0, 3, 1, 2, 4).reshape(b * cams, c, h, w6 // cams)


class Fusion(nn.Module):
    def __init__(self, c):
        super().__init__()
        self.v_conv_i, self.v_conv_l = VertConv(c, c // 2, c), VertConv(c, c // 2, c)
        self.atten = MultiHeadAttention(c, 4)

    def forward(self, xi, xl):
        pi = panorama(xi)
        si, sl = self.v_conv_i(pi), self.v_conv_l(xl)
        tokens = torch.cat([si, sl], 2).transpose(1, 2)
        fused = (tokens + self.atten(tokens)).transpose(1, 2)
        fi, fl = fused[:, :, :si.shape[2]], fused[:, :, si.shape[2]:]
        xi = xi + cameras(fi.unsqueeze(2).expand(-1, -1, pi.shape[2], -1))
        return xi, xl + fl.unsqueeze(2).expand(-1, -1, xl.shape[2], -1)


class ContextGating(nn.Module):
    def __init__(self, dim):
        super().__init__()
        self.gating_weights = nn.Parameter(torch.randn(dim, dim) / math.sqrt(dim))
        self.bn1 = nn.BatchNorm1d(dim)

    def forward(self, x):
        return x * torch.sigmoid(self.bn1(x @ self.gating_weights))


class NetVLADLoupe(nn.Module):
    def __init__(self, dim=256, clusters=32, out=128):
        super().__init__()
        self.cluster_weights = nn.Parameter(torch.randn(dim, clusters))
        self.cluster_weights2 = nn.Parameter(torch.randn(1, dim, clusters))
        self.hidden1_weights = nn.Parameter(torch.randn(clusters * dim, out))
        self.bn1, self.bn2 = nn.BatchNorm1d(clusters), nn.BatchNorm1d(out)
        self.context_gating = ContextGating(out)
        self.dim, self.clusters = dim, clusters

    def forward(self, x):  # B x dim x N
        x = x.transpose(1, 2).contiguous()  # B x N x dim
        b, n, _ = x.shape
        act = torch.softmax(self.bn1((x.reshape(-1, self.dim) @ self.cluster_weights)), -1).view(b, n, self.clusters)
        a = act.sum(-2, keepdim=True) * self.cluster_weights2
        vlad = (act.transpose(2, 1) @ x).transpose(2, 1) - a
        vlad = F.normalize(F.normalize(vlad, dim=1).reshape(b, -1), dim=1)
        return self.context_gating(vlad @ self.hidden1_weights)


class LCPR(nn.Module):
    def __init__(self):
        super().__init__()
        self.conv1_i = nn.Conv2d(3, 64, 7, 2, 3, bias=False)
        self.bn1_i = nn.BatchNorm2d(64)
        self.conv_l = nn.Conv2d(1, 64, 1)
        self.layer1_i = resnet_layer(64, 64, 1)
        for name, cin, cout in (("2", 64, 128), ("3", 128, 256), ("4", 256, 512)):
            setattr(self, "layer%s_i" % name, resnet_layer(cin, cout, 2))
            setattr(self, "layer%s_l" % name, resnet_layer(cin, cout, 2))
        for k, c in enumerate((64, 128, 256, 512), 1):
            setattr(self, "fusion%d" % k, Fusion(c))
        self.v_conv_i, self.v_conv_l = VertConv(512, 256, 256), VertConv(512, 256, 256)
        self.netvlad_i, self.netvlad_l = NetVLADLoupe(), NetVLADLoupe()
        self.eca = nn.Module()
        self.eca.conv = nn.Conv1d(1, 1, 3, padding=1, bias=False)

    def forward(self, images, lidar):
        xi = images.reshape(-1, *images.shape[2:])
        xi = F.max_pool2d(F.relu(self.bn1_i(self.conv1_i(xi))), 3, 2, 1)
        xi, xl = self.fusion1(self.layer1_i(xi), self.conv_l(lidar))
        xi, xl = self.fusion2(self.layer2_i(xi), self.layer2_l(xl))
        xi, xl = self.fusion3(self.layer3_i(xi), self.layer3_l(xl))
        xi, xl = self.fusion4(self.layer4_i(xi), self.layer4_l(xl))
        d = torch.cat([self.netvlad_i(self.v_conv_i(panorama(xi))), self.netvlad_l(self.v_conv_l(xl))], 1)
        gate = torch.sigmoid(self.eca.conv(d.unsqueeze(1))).squeeze(1)  # global pooling of a 1x1 map is d
        return F.normalize(d * gate, dim=1)


def parity_weights(net, plan_path, seed):
    torch.manual_seed(seed)
    state = net.state_dict()
    with open(plan_path) as f:
        next(f)
        for line in f:
            key, shape, kind, scale, offset = line.rstrip("\n").split("\t")
            shape = [] if shape in ("", "scalar") else [int(s) for s in shape.split("x")]
            if kind == "skip":
                state[key].zero_()
                continue
            draw = torch.randn(shape) if kind == "randn" else torch.rand(shape)
            state[key].copy_(draw * float(scale) + float(offset))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--parity", required=True)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--iterations", type=int, default=10)
    p.add_argument("--warmup", type=int, default=3)
    a = p.parse_args()
    torch.set_num_threads(a.threads)
    net = LCPR().eval()
    cases = json.load(open(a.parity + "/cases.json"))["cases"]
    with torch.inference_mode():
        for c in cases:
            parity_weights(net, a.parity + "/init_plan.tsv", c["weight_seed"])
            torch.manual_seed(c["input_seed"])
            images, lidar = torch.randn(c["image_shape"]), torch.randn(c["lidar_shape"])
            diff = (net(images, lidar) - torch.tensor(c["descriptor"])).abs().max().item()
            print("parity case %s: max |diff| to the reference's descriptor %.3g" % (c["name"], diff))
            if diff > 1e-4:
                raise SystemExit("reference_forward.py: the network is not the reference's (diff %.3g)" % diff)
        images, lidar = torch.randn(1, 6, 3, 256, 704), torch.randn(1, 1, 32, 1056)
        times = []
        for i in range(a.warmup + a.iterations):
            t0 = time.perf_counter()
            net(images, lidar)
            if i >= a.warmup:
                times.append((time.perf_counter() - t0) * 1e3)
    times.sort()
    print("reference PyTorch forward, paper size, batch 1, %d threads: min %.1f ms median %.1f ms (%d iterations)"
          % (a.threads, times[0], times[len(times) // 2], len(times)))


if __name__ == "__main__":
    main()
