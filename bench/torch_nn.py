#!/usr/bin/env python3
"""PyTorch side of the learning and detector comparisons (issue 7, `bench/run`).

Both run on the CPU with `torch.set_num_threads(1)` (and one interop thread);
`bench/run` also pins the process to one core. Our side is
`crates/toponav-learn/examples/peer_nn.rs`; the work mirrors it:

mlp: the reference Q-network update of `toponav_learn::rl::bench`
  (`QNet::update` with the default `DqnConfig`): MLP 64-256-256-7 (ReLU),
  a fixed batch of 128 random transitions (states and next states in
  [-1, 1), 5 % terminal, every next action valid, one primitive step),
  target network forward on the next states (no Double DQN, so no online
  forward on them), y = r + 0.99 (1 - done) max_a' Q_target(s', a'),
  online forward, Q(s, a) of the taken actions, Huber loss (delta 1, batch
  mean), backward, global gradient-norm clipping at 10, Adam (lr 1e-4,
  betas 0.9/0.999, eps 1e-8, PyTorch's default implementation), and the
  hard target copy every 1,000 updates.
  Prints {"peer": "pytorch", "bench": "mlp_update", "updates_per_s": ...}.

detector --dump FILE: the default detector of `toponav_learn::detector`
  (FILE is written by `peer_nn detector --dump FILE`: shapes, the 2x2 ROI
  bins of the 640 windows, one sampled set of 64 training windows with their
  box targets): stem conv 3x3/2 (3->16) + ReLU; three stages of one basic
  residual block (16, 32/2, 64/2; conv 3x3 + ReLU + conv 3x3, 1x1 strided
  projection when the shape changes, SkipInit scalar on the branch, no batch
  norm, ReLU after the sum); CBAM on the final 64x8x16 map (channel MLP
  64-8-64 on average- and max-pooled vectors, spatial conv 7x7 on the
  channel mean and max); ROI max pooling of each window into its 2x2 bins
  (the same cells as ours: maxima over each distinct row range, then over
  each distinct bin's columns, then a gather of the distinct bins per
  window; indices precomputed once); fc 256->64 + ReLU (f_ROI); P_ROI logit 64->1 and box 64->4.
  forward_net_ms: all 640 windows, under `torch.inference_mode()`.
  train_step_ms: the 64 sampled windows, binary cross-entropy with logits
  (mean over the 64) + smooth-L1 (beta 1/9, summed over the positives'
  4 coordinates / positives), backward into the parameters (no optimiser
  step, no input gradient), gradients set to None between steps (untimed).
  Prints {"peer": "pytorch", "bench": "detector", "forward_net_ms": ...,
  "train_step_ms": ...} (medians over --reps calls).
"""

import argparse
import copy
import json
import statistics
import time

import torch
import torch.nn as nn
import torch.nn.functional as F


def one_thread():
    torch.set_num_threads(1)
    try:
        torch.set_interop_threads(1)
    except (RuntimeError, AttributeError):
        pass


def mlp(args):
    g = torch.Generator().manual_seed(0)
    online = nn.Sequential(
        nn.Linear(64, 256), nn.ReLU(), nn.Linear(256, 256), nn.ReLU(), nn.Linear(256, 7)
    )
    target = copy.deepcopy(online)
    for p in target.parameters():
        p.requires_grad_(False)
    opt = torch.optim.Adam(online.parameters(), lr=1e-4, betas=(0.9, 0.999), eps=1e-8)
    b = 128
    s = torch.rand(b, 64, generator=g) * 2 - 1
    a = torch.randint(0, 7, (b, 1), generator=g)
    r = torch.rand(b, generator=g) * 2 - 1
    s2 = torch.rand(b, 64, generator=g) * 2 - 1
    done = (torch.rand(b, generator=g) < 0.05).float()
    mask = torch.ones(b, 7, dtype=torch.bool)
    steps = torch.ones(b)
    gamma, delta, clip, period = 0.99, 1.0, 10.0, 1000
    params = list(online.parameters())
    updates = 0

    def update():
        nonlocal updates
        with torch.no_grad():
            qt = target(s2).masked_fill(~mask, float("-inf"))
            v = qt.max(dim=1).values
            v = torch.where(mask.any(dim=1), v, torch.zeros_like(v))
            y = r + gamma**steps * (1 - done) * v
        q = online(s).gather(1, a).squeeze(1)
        loss = F.huber_loss(q, y, delta=delta)
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(params, clip)
        opt.step()
        updates += 1
        if updates % period == 0:
            target.load_state_dict(online.state_dict())
        return loss

    for _ in range(args.warmup):
        update()
    sink = 0.0
    t0 = time.perf_counter()
    for _ in range(args.steps):
        sink += float(update().detach())
    dt = time.perf_counter() - t0
    print(json.dumps({
        "peer": "pytorch", "bench": "mlp_update", "version": torch.__version__,
        "threads": torch.get_num_threads(), "steps": args.steps,
        "updates_per_s": args.steps / dt, "ms_per_update": dt * 1e3 / args.steps,
        "params": sum(p.numel() for p in params),
    }))


class Block(nn.Module):
    def __init__(self, cin, cout, stride):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1)
        self.proj = nn.Conv2d(cin, cout, 1, stride, 0) if (cin != cout or stride != 1) else None
        self.alpha = nn.Parameter(torch.zeros(1))

    def forward(self, x):
        h = self.conv2(F.relu(self.conv1(x)))
        y = self.proj(x) if self.proj is not None else x
        return F.relu(y + self.alpha * h)


class Cbam(nn.Module):
    def __init__(self, c, reduction):
        super().__init__()
        hidden = max(c // max(reduction, 1), 4)
        self.mlp1 = nn.Linear(c, hidden)
        self.mlp2 = nn.Linear(hidden, c)
        self.spatial = nn.Conv2d(2, 1, 7, 1, 3)

    def forward(self, x):  # x: 1 x C x H x W
        pooled = torch.stack([x.mean(dim=(2, 3))[0], x.flatten(2).max(dim=2).values[0]])
        out = self.mlp2(F.relu(self.mlp1(pooled)))
        mc = torch.sigmoid(out[0] + out[1])
        x1 = x * mc.view(1, -1, 1, 1)
        desc = torch.cat([x1.mean(dim=1, keepdim=True), x1.max(dim=1, keepdim=True).values], dim=1)
        return x1 * torch.sigmoid(self.spatial(desc))


class Detector(nn.Module):
    def __init__(self, dump):
        super().__init__()
        w = dump["widths"]
        self.stem = nn.Conv2d(3, w[0], 3, 2, 1)
        blocks, cin = [], w[0]
        for i, c in enumerate(w):
            blocks.append(Block(cin, c, 1 if i == 0 else 2))
            cin = c
        self.blocks = nn.Sequential(*blocks)
        self.cbam = Cbam(cin, dump["cbam_reduction"])
        self.c = cin
        self.fc = nn.Linear(cin * 4, dump["feature_len"])
        self.cls = nn.Linear(dump["feature_len"], 1)
        self.reg = nn.Linear(dump["feature_len"], 4)
        # Bin cells as gather indices (ranges padded by repeating their first cell).
        bins = [b for win in dump["bins"] for b in win]
        yr = sorted({(b[0], b[1]) for b in bins})
        ky = max(y1 - y0 for y0, y1 in yr)
        self.kx = max(b[3] - b[2] for b in bins)
        self.fw = dump["feature_hw"][1]
        self.register_buffer("yidx", torch.tensor(
            [list(range(y0, y1)) + [y0] * (ky - (y1 - y0)) for y0, y1 in yr]))
        ypos = {r: i for i, r in enumerate(yr)}
        self.bins = [tuple(b) for b in bins]

    def cells_of(self, wins):
        """Gather indices for the bins of windows `wins`, precomputed once:
        the distinct bins' kx flat cells into the row-range maxima (nYr x W),
        and for each bin of each window the index of its distinct bin."""
        wanted = [self.bins[4 * w + k] for w in torch.as_tensor(wins).tolist() for k in range(4)]
        uniq = sorted(set(wanted))
        upos = {b: i for i, b in enumerate(uniq)}
        ypos = {r: i for i, r in enumerate(sorted({(b[0], b[1]) for b in self.bins}))}
        cells = torch.tensor([
            [ypos[(b[0], b[1])] * self.fw + x
             for x in list(range(b[2], b[3])) + [b[2]] * (self.kx - (b[3] - b[2]))]
            for b in uniq]).reshape(-1)
        return cells, torch.tensor([upos[b] for b in wanted])

    def features(self, x):
        return self.cbam(self.blocks(F.relu(self.stem(x))))

    def head(self, f, cells):
        f0 = f[0]  # C x H x W
        rowmax = f0[:, self.yidx, :].max(dim=2).values.reshape(self.c, -1)  # C x (nYr W)
        flat, of_bin = cells
        u = rowmax.index_select(1, flat).view(self.c, -1, self.kx).max(dim=2).values  # C x distinct
        v = u.index_select(1, of_bin).view(self.c, -1, 4)  # C x windows x 4
        pooled = v.permute(1, 0, 2).reshape(-1, self.c * 4)  # windows x (C * 4), channel-major
        froi = F.relu(self.fc(pooled))
        return self.cls(froi).squeeze(1), self.reg(froi), froi


def detector(args):
    dump = json.load(open(args.dump))
    torch.manual_seed(0)
    m = Detector(dump)
    c, h, w = dump["input"]
    idx = torch.arange(h * w * 3)
    # The same synthetic image as ours: RGB8 (i * 37 % 251), scaled to [-0.5, 0.5].
    x = ((idx * 37 % 251).float() / 255.0 - 0.5).view(h, w, 3).permute(2, 0, 1).unsqueeze(0).contiguous()
    all_w = m.cells_of(torch.arange(len(dump["bins"])))
    picked = m.cells_of(torch.tensor(dump["sampled"]))
    pos = [i for i, t in enumerate(dump["targets"]) if t is not None]
    pos_i = torch.tensor(pos)
    tgt = torch.tensor([dump["targets"][i] for i in pos], dtype=torch.float32)
    ylab = torch.zeros(len(dump["sampled"]))
    ylab[pos_i] = 1.0
    params = list(m.parameters())

    def fwd():
        with torch.inference_mode():
            return m.head(m.features(x), all_w)

    def train():
        logit, reg, _ = m.head(m.features(x), picked)
        loss = F.binary_cross_entropy_with_logits(logit, ylab)
        if len(pos):
            loss = loss + F.smooth_l1_loss(reg[pos_i], tgt, beta=1.0 / 9.0, reduction="sum") / len(pos)
        loss.backward()
        return loss

    def timed(fn, reset=None):
        for _ in range(args.warmup):
            if reset:
                reset()
            fn()
        out = []
        for _ in range(args.reps):
            if reset:
                reset()
            t0 = time.perf_counter()
            fn()
            out.append((time.perf_counter() - t0) * 1e3)
        return statistics.median(out)

    def zero():
        for p in params:
            p.grad = None

    f_ms = timed(fwd)
    t_ms = timed(train, zero)
    print(json.dumps({
        "peer": "pytorch", "bench": "detector", "version": torch.__version__,
        "threads": torch.get_num_threads(), "reps": args.reps,
        "params": sum(p.numel() for p in params), "params_ours": dump["params"],
        "forward_net_ms": f_ms, "train_step_ms": t_ms,
    }))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", choices=["mlp", "detector"])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--warmup", type=int, default=50)
    ap.add_argument("--reps", type=int, default=300)
    ap.add_argument("--dump")
    a = ap.parse_args()
    one_thread()
    if a.what == "mlp":
        mlp(a)
    else:
        if not a.dump:
            ap.error("detector needs --dump FILE (from peer_nn detector --dump FILE)")
        detector(a)


if __name__ == "__main__":
    main()
