# The Python side of bench_checkpoint_io: torch.save / torch.load of the same reference-layout
# checkpoint to and from io.BytesIO. Run with /usr/bin/python3 (python3-torch 1.13).
import io, json, sys, time, torch
sd = {}
for line in open(sys.argv[1] if len(sys.argv) > 1 else '../shared/parity/state_dict_keys.tsv'):
    k, s, d = line.rstrip('\n').split('\t')
    sd[k] = torch.zeros(json.loads(s), dtype=torch.int64) if 'int64' in d else torch.randn(json.loads(s))
ck = {'epoch': 1, 'net': sd, 'scheduler': None}
def best(f, n=5):
    t = []
    for _ in range(n):
        a = time.perf_counter(); f(); t.append(time.perf_counter() - a)
    return min(t), sorted(t)[len(t)//2]
buf = io.BytesIO(); torch.save(ck, buf); data = buf.getvalue()
print('torch.save to BytesIO: best %.1f ms median %.1f ms' % tuple(x*1e3 for x in best(lambda: torch.save(ck, io.BytesIO()))))
print('torch.load from BytesIO: best %.1f ms median %.1f ms' % tuple(x*1e3 for x in best(lambda: torch.load(io.BytesIO(data)))))
print(len(data))
