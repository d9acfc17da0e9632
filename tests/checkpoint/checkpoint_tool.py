"""Test helper for the checkpoint layer, run with Debian's /usr/bin/python3 (python3-torch 1.13).

  checkpoint_tool.py generate OUTDIR KEYS_TSV   write checkpoints in every form torch.save has,
                                                and OUTDIR/manifest.json describing each one
  checkpoint_tool.py walk FILE OUT              torch.load FILE, write its description to OUT (JSON)
  checkpoint_tool.py load-strict FILE TSV OUT   torch.load FILE (the reference layout), a strict
                                                load_state_dict of its 'net' into a module with the
                                                keys of TSV and a StepLR load_state_dict of its
                                                'scheduler'; write what was loaded to OUT (JSON)

A description lists every node of the loaded object in order, one record each, so that the C++
tests can compare what our reader returns with what PyTorch itself loads, bit for bit (tensors by
the CRC-32 of their bytes, floats by their bits).
"""
import collections
import io
import json
import os
import struct
import sys
import zipfile
import zlib

import torch


def tensor_bytes(t):
    t = t.detach().contiguous().reshape(-1)
    return t.view(torch.uint8).numpy().tobytes() if t.numel() else b""


def key_token(k):
    if isinstance(k, bool) or isinstance(k, int):
        return "i:%d" % int(k)
    if isinstance(k, str):
        return "s:" + k
    return "r:" + repr(k)


def int_text(v):
    if -(2 ** 63) <= v < 2 ** 63:
        return str(v)
    n = (v.bit_length() + 8) // 8
    b = v.to_bytes(n, "little", signed=True)
    while len(b) > 1 and ((b[-1] == 0 and b[-2] < 0x80) or (b[-1] == 0xFF and b[-2] >= 0x80)):
        b = b[:-1]
    return "big:" + b.hex()


def describe(obj):
    out = []
    storages = {}

    def walk(path, v):
        rec = {"path": path}
        if isinstance(v, torch.Tensor):
            st = v.storage()
            group = storages.setdefault(st.data_ptr() if st.size() else ("empty", id(st)), len(storages))
            rec.update(type="Tensor", dtype=str(v.dtype).replace("torch.", ""), shape=list(v.shape),
                       stride=list(v.stride()), offset=v.storage_offset(), storage_numel=st.size(),
                       storage=group, requires_grad=bool(v.requires_grad),
                       crc=zlib.crc32(tensor_bytes(v)))
            out.append(rec)
        elif isinstance(v, dict):
            rec.update(type="OrderedDict" if isinstance(v, collections.OrderedDict) else "dict", len=len(v))
            out.append(rec)
            for k, x in v.items():
                walk(path + [key_token(k)], x)
            meta = getattr(v, "_metadata", None)
            if meta is not None:
                walk(path + ["@_metadata"], meta)
        elif isinstance(v, (list, tuple)):
            rec.update(type="list" if isinstance(v, list) else "tuple", len=len(v))
            out.append(rec)
            for i, x in enumerate(v):
                walk(path + ["#%d" % i], x)
        elif v is None:
            rec.update(type="None")
            out.append(rec)
        elif isinstance(v, bool):
            rec.update(type="bool", value=v)
            out.append(rec)
        elif isinstance(v, int):
            rec.update(type="int", value=int_text(v))
            out.append(rec)
        elif isinstance(v, float):
            rec.update(type="float", value=struct.pack("<d", v).hex())
            out.append(rec)
        elif isinstance(v, str):
            rec.update(type="str", value=v)
            out.append(rec)
        elif isinstance(v, bytes):
            rec.update(type="bytes", value=v.hex())
            out.append(rec)
        else:
            raise TypeError("cannot describe %r" % type(v))

    walk([], obj)
    return out


class KeyedModule(torch.nn.Module):
    """A module with parameters and buffers of exactly the given keys and shapes."""


def keyed_module(rows, seed=0):
    g = torch.Generator().manual_seed(seed)
    root = KeyedModule()
    for key, shape, dtype in rows:
        *path, leaf = key.split(".")
        m = root
        for p in path:
            if p not in m._modules:
                m.add_module(p, KeyedModule())
            m = m._modules[p]
        if dtype == torch.int64:
            m.register_buffer(leaf, torch.randint(0, 1000, shape, generator=g, dtype=torch.int64))
        elif leaf.startswith("running_"):
            m.register_buffer(leaf, torch.rand(shape, generator=g) + 0.5)
        else:
            m.register_parameter(leaf, torch.nn.Parameter(torch.randn(shape, generator=g)))
    return root


def read_keys(tsv):
    rows = []
    for line in open(tsv):
        if not line.strip():
            continue
        key, shape, dtype = line.rstrip("\n").split("\t")
        rows.append((key, json.loads(shape), getattr(torch, dtype.replace("torch.", ""))))
    return rows


class Evil:
    """Pickles as a call of os.system: a checkpoint reader must refuse it, never run it."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (os.system, ("touch " + self.marker,))


def special_values():
    f = torch.tensor([0.0, -0.0, 1.5, float("inf"), float("-inf"), float("nan"), 1e-40, 3.4e38, -2.0])
    return {
        "f32": f.reshape(3, 3),
        "f64": torch.tensor([1.0 / 3.0, -1e-310, 1e300, float("nan")], dtype=torch.float64),
        "f16": torch.tensor([0.0, -0.0, 65504.0, 6e-8, float("inf"), 0.1], dtype=torch.float16),
        "bf16": torch.tensor([1.0, -3.0e38, 1e-30, float("nan"), 0.1], dtype=torch.bfloat16).reshape(5, 1),
        "i64": torch.tensor([-(2 ** 63), 2 ** 63 - 1, 0, -1], dtype=torch.int64),
        "i32": torch.tensor([[-(2 ** 31), 2 ** 31 - 1], [7, -7]], dtype=torch.int32),
        "i16": torch.tensor([-32768, 32767, 5], dtype=torch.int16),
        "i8": torch.tensor([-128, 127, 0], dtype=torch.int8),
        "u8": torch.arange(0, 256, dtype=torch.uint8).reshape(16, 16),
        "bool": torch.tensor([[True, False, True]]),
    }


def generate(out, tsv):
    torch.manual_seed(1)
    rows = read_keys(tsv)
    files = {}
    saved = {}

    def save(name, obj, **kw):
        path = os.path.join(out, name)
        torch.save(obj, path, **kw)
        saved[name] = obj
        files[name] = describe(torch.load(path))

    # The reference layout with the real LCPR keys, as the reference training writes it.
    net = keyed_module(rows, seed=3)
    opt = torch.optim.Adam(net.parameters(), lr=1e-5)
    sched = torch.optim.lr_scheduler.StepLR(opt, step_size=1, gamma=0.5)
    opt.step()
    sched.step()
    save("reference.pth", {"epoch": 7, "net": net.state_dict(), "scheduler": sched.state_dict()})

    small_rows = [r for r in rows if r[0].startswith(("conv1_i.", "bn1_i.", "conv_l.", "layer1_i.0.", "eca."))]
    small = keyed_module(small_rows, seed=4)
    small_opt = torch.optim.Adam(small.parameters(), lr=1e-3)
    for p in small.parameters():
        p.grad = torch.ones_like(p)
    small_opt.step()
    ref_small = {"epoch": 2, "net": small.state_dict(), "scheduler": {"step_size": 1, "gamma": 0.5, "base_lrs": [1e-05]}}
    save("small_reference_legacy.pth", ref_small, _use_new_zipfile_serialization=False)
    save("small_reference_zip.pth", ref_small)
    save("bare_state_dict.pth", small.state_dict())
    save("data_parallel.pth", torch.nn.DataParallel(small).state_dict())
    save("fp16_state_dict.pth", {k: v.half() if v.is_floating_point() else v for k, v in small.state_dict().items()})
    files["fp16_state_dict.pth.float"] = describe(
        {k: v.half().float() if v.is_floating_point() else v for k, v in small.state_dict().items()})
    save("f64_state_dict.pth", {k: v.double() if v.is_floating_point() else v for k, v in small.state_dict().items()})
    save("adam.pth", small_opt.state_dict())
    save("small_module.pth", {"net": small.state_dict()})  # the parameters the C++ small module is given

    save("dtypes.pth", special_values())
    save("dtypes_legacy.pth", special_values(), _use_new_zipfile_serialization=False)
    save("one_entry.pth", {"only": torch.arange(5, dtype=torch.float32)})
    base = torch.arange(24, dtype=torch.float32).reshape(4, 6)
    views = {"base": base, "t": base.t(), "slice": base[1:, ::2], "narrow": base.narrow(1, 2, 3),
             "row": base[2], "elem": base[3, 5], "list": [base[0], base.t()[1:]],
             "other": torch.arange(6, dtype=torch.int64).reshape(2, 3).t()}
    save("views.pth", views)
    save("views_legacy.pth", views, _use_new_zipfile_serialization=False)
    values = collections.OrderedDict()
    values["zero_d"] = torch.tensor(3.5)
    values["zero_d_int"] = torch.tensor(-4, dtype=torch.int64)
    values["empty"] = torch.empty(0, 3)
    values["empty_i64"] = torch.zeros(2, 0, dtype=torch.int64)
    values["int"] = 5
    values["ints"] = [0, 255, 256, 65535, 65536, -1, -(2 ** 31), 2 ** 31, 2 ** 63 - 1, -(2 ** 63)]
    values["big"] = [2 ** 64, -(2 ** 64) - 3, 2 ** 200, 0x1950A86A20F9469CFC6C]
    values["float"] = [0.1, -0.0, float("inf"), 1e-320, float("nan")]
    values["str"] = ["", "net", "ünïcödé ✓", "a\nb"]
    values["bytes"] = [b"", b"\x00\x01\xff", bytes(range(256))]
    values["none"] = None
    values["bools"] = [True, False]
    values["tuple"] = (1, (2, (3,)), ())
    values["int_keys"] = {0: "a", 1: [1, 2], -5: {2: 3}}
    values["nested"] = collections.OrderedDict([("x", collections.OrderedDict([("y", [torch.ones(2)])]))])
    values["param"] = torch.nn.Parameter(torch.randn(3))
    values["size"] = torch.Size([2, 3])
    save("values.pth", values)
    save("values_legacy.pth", values, _use_new_zipfile_serialization=False)
    save("values_protocol4.pth", values, pickle_protocol=4)
    save("views_protocol5.pth", views, pickle_protocol=5)

    import torchvision
    resnet = torchvision.models.resnet18()  # random init: nothing can be downloaded
    save("resnet18.pth", resnet.state_dict())
    # The old torchvision file layout: a plain dict without BatchNorm counters (pre-0.4.1).
    old = {k: v for k, v in resnet.state_dict().items() if not k.endswith("num_batches_tracked")}
    save("resnet18_old.pth", old)
    save("resnet18_no_layer4.pth", collections.OrderedDict(
        (k, v) for k, v in resnet.state_dict().items() if not k.startswith("layer4.")))
    save("resnet_foreign_keys.pth", {"conv1.weight": resnet.conv1.weight.detach(),
                                     "layer1.0.conv3.weight": torch.zeros(256, 64, 1, 1), "head.bias": torch.zeros(3)})

    # Mismatches against the small module: one key missing, one extra, one of the wrong shape.
    bad = collections.OrderedDict(small.state_dict())
    del bad["bn1_i.running_var"]
    bad["extra.weight"] = torch.zeros(2, 2)
    bad["conv1_i.weight"] = torch.zeros(64, 3, 5, 5)
    bad["bn1_i.bias"] = 3
    save("mismatch.pth", bad)
    # BatchNorm counters absent: the generic modules have version 1, so PyTorch fills in 0.
    save("no_counters.pth", collections.OrderedDict(
        (k, v) for k, v in small.state_dict().items() if not k.endswith("num_batches_tracked")))

    # zip64 records (what an archive over 4 GiB has): repack a torch.save archive.
    src = zipfile.ZipFile(os.path.join(out, "bare_state_dict.pth"))
    with zipfile.ZipFile(os.path.join(out, "zip64.pth"), "w", zipfile.ZIP_STORED) as z:
        for info in src.infolist():
            with z.open(info.filename, "w", force_zip64=True) as f:
                f.write(src.read(info.filename))
    files["zip64.pth"] = describe(torch.load(os.path.join(out, "zip64.pth")))

    marker = os.path.join(out, "EXECUTED")
    torch.save({"x": Evil(marker)}, os.path.join(out, "evil.pth"))
    torch.save({"x": Evil(marker)}, os.path.join(out, "evil_legacy.pth"), _use_new_zipfile_serialization=False)
    torch.jit.save(torch.jit.script(torch.nn.Linear(2, 2)), os.path.join(out, "torchscript.pt"))

    with open(os.path.join(out, "manifest.json"), "w") as f:
        json.dump({"files": files, "torch": torch.__version__}, f)


def load_strict(path, tsv, out):
    ck = torch.load(path)
    assert type(ck) is dict, type(ck)
    assert list(ck.keys())[:3] == ["epoch", "net", "scheduler"], list(ck.keys())
    assert type(ck["net"]) is dict, type(ck["net"])
    rows = read_keys(tsv)
    net = keyed_module(rows)
    missing, unexpected = net.load_state_dict(ck["net"], strict=True)
    assert not missing and not unexpected
    sd = net.state_dict()
    for key, shape, dtype in rows:
        assert sd[key].dtype == dtype and list(sd[key].shape) == shape, key
        assert torch.equal(sd[key], ck["net"][key]), key
    opt = torch.optim.Adam(net.parameters(), lr=1e-5)
    sched = torch.optim.lr_scheduler.StepLR(opt, step_size=1, gamma=0.5)
    sched.load_state_dict(ck["scheduler"])
    with open(out, "w") as f:
        json.dump({"epoch": ck["epoch"], "keys": len(sd), "last_epoch": sched.last_epoch,
                   "describe": describe(ck)}, f)


def main():
    cmd = sys.argv[1]
    if cmd == "generate":
        generate(sys.argv[2], sys.argv[3])
    elif cmd == "walk":
        with open(sys.argv[3], "w") as f:
            json.dump(describe(torch.load(sys.argv[2])), f)
    elif cmd == "load-strict":
        load_strict(sys.argv[2], sys.argv[3], sys.argv[4])
    else:
        raise SystemExit("unknown command " + cmd)


if __name__ == "__main__":
    main()
