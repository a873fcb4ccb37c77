"""Train YOLACT++ on rendered YCB scenes + the real training scenes, resumably, on the CPU.

    /usr/bin/python3 -m objrecon_yolact.train --config yolact_plus_resnet18_light \\
        --data out/train-data --real ../shared/data/ycbv --heldout 0002 \\
        --out out/train-yolact --iters 20000 --batch 8 --threads 2 [--resume]

CKPT_DIR holds:
  last.pt         model + optimizer + next iteration + RNG states + stage times (atomic writes,
                  every --ckpt-minutes, at the end, and on SIGTERM / SIGINT)
  best.pt         the model with the best validation `combined` metric so far (at the best
                  score threshold of evaluate.SWEEP)
  train.log       the progress lines (also on stdout)
  metrics.jsonl   one line per validation
  timings.json    seconds per stage (cache build, training, validation, checkpointing), summed
                  over all sessions, plus seconds per iteration
  split.json      the scenes used for training and the held-out ones

Determinism: batch k is drawn from numpy's default_rng([seed, k]) and the torch RNG is reseeded
with (seed, k) before each step, so a resumed run draws exactly the batches it would have drawn.
"""
import os

# OpenMP threads that spin while they wait burn the shared cores: on this 2-core machine, at load
# 7, a batch-8 step took 13-26 s with the default (active) policy and 3.8 s with PASSIVE. The
# runtime reads this when it loads, so it is set before torch is imported.
os.environ.setdefault('OMP_WAIT_POLICY', 'PASSIVE')

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import signal  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from concurrent.futures import ThreadPoolExecutor  # noqa: E402

import numpy as np  # noqa: E402
import torch  # noqa: E402

from . import augment, data, evaluate  # noqa: E402
from .loss import LossConfig, YolactLoss  # noqa: E402


# ---------------------------------------------------------------------------------------------
def parse_args(argv=None):
    p = argparse.ArgumentParser(prog='objrecon_yolact.train', description=__doc__.split('\n')[0])
    p.add_argument('--config', default='yolact_plus_resnet18_light')
    p.add_argument('--data', nargs='*', default=[], help='rendered scene folders or folders of them')
    p.add_argument('--real', default=None, help='root of the real YCB-Video scenes')
    p.add_argument('--heldout', nargs='*', default=['0002'], help='real scenes never trained on')
    p.add_argument('--train-scenes', nargs='*', default=None,
                   help='real scenes to train on (default: all but the held-out ones)')
    p.add_argument('--out', required=True, help='checkpoint folder')
    p.add_argument('--cache', default=None, help='decoded-frame cache (default OUT/cache)')
    p.add_argument('--iters', type=int, default=20000)
    p.add_argument('--batch', type=int, default=8)
    p.add_argument('--threads', type=int, default=2)
    p.add_argument('--resume', action='store_true')
    p.add_argument('--seed', type=int, default=1)
    p.add_argument('--optimizer', choices=['adamw', 'sgd'], default='adamw')
    p.add_argument('--lr', type=float, default=None, help='default: 1e-3 (adamw), 1e-3 (sgd)')
    p.add_argument('--weight-decay', type=float, default=None, help='default: 0.05 (adamw), 5e-4 (sgd)')
    p.add_argument('--warmup', type=int, default=300, help='linear warm-up iterations')
    p.add_argument('--schedule', choices=['cosine', 'step'], default='cosine')
    p.add_argument('--lr-steps', type=float, nargs='*', default=[0.7, 0.9],
                   help='step schedule: fractions of --iters where lr *= 0.1')
    p.add_argument('--min-lr-frac', type=float, default=0.02, help='cosine floor, share of lr')
    p.add_argument('--clip', type=float, default=10.0, help='gradient-norm clip (0 = off)')
    p.add_argument('--input-size', type=int, default=None, help='override the config input size')
    p.add_argument('--ckpt-minutes', type=float, default=10.0)
    p.add_argument('--max-minutes', type=float, default=0,
                   help='stop (with a checkpoint) after this much training time in this session')
    p.add_argument('--val-every', type=int, default=500)
    p.add_argument('--val-frames', type=int, default=10)
    p.add_argument('--val-score', type=float, default=0.3)
    p.add_argument('--log-every', type=int, default=10)
    p.add_argument('--dcn', choices=['gridsample', 'torchvision'], default='gridsample',
                   help='deformable-convolution kernel used while training (same maths)')
    p.add_argument('--prefetch', type=int, default=1,
                   help='build the next batch in a thread while the step runs (1/0)')
    p.add_argument('--p-real', type=float, default=None,
                   help='share of real backgrounds when rendered frames exist (default 0.4)')
    return p.parse_args(argv)


class Log:
    def __init__(self, path):
        self.f = open(path, 'a', buffering=1)

    def __call__(self, msg):
        line = time.strftime('%H:%M:%S ') + msg
        print(line, flush=True)
        self.f.write(line + '\n')


def atomic_save(obj, path):
    tmp = path + '.tmp'
    torch.save(obj, tmp)
    os.replace(tmp, path)


def atomic_json(obj, path):
    tmp = path + '.tmp'
    with open(tmp, 'w') as f:
        json.dump(obj, f, indent=1)
    os.replace(tmp, path)


def lr_at(it, args, base_lr):
    """Learning rate of iteration it (0-based): linear warm-up from base/10, then cosine to
    min_lr_frac * base or steps of 0.1."""
    if it < args.warmup:
        return base_lr * (0.1 + 0.9 * it / max(1, args.warmup))
    if args.schedule == 'step':
        k = sum(1 for f in args.lr_steps if it >= f * args.iters)
        return base_lr * (0.1 ** k)
    t = (it - args.warmup) / max(1, args.iters - args.warmup)
    lo = args.min_lr_frac
    return base_lr * (lo + (1 - lo) * 0.5 * (1 + math.cos(math.pi * min(1.0, t))))


def default_model_factory(config_name, input_size=None):
    from .model import build_model
    kw = {'input_size': input_size} if input_size else {}
    return build_model(config_name, **kw)


def make_optimizer(model, args):
    if args.optimizer == 'adamw':
        lr = args.lr or 1e-3
        wd = 0.05 if args.weight_decay is None else args.weight_decay
        decay, no_decay = [], []
        for n, p in model.named_parameters():
            (no_decay if p.ndim <= 1 else decay).append(p)
        opt = torch.optim.AdamW([{'params': decay, 'weight_decay': wd},
                                 {'params': no_decay, 'weight_decay': 0.0}], lr=lr)
    else:
        lr = args.lr or 1e-3
        wd = 5e-4 if args.weight_decay is None else args.weight_decay
        opt = torch.optim.SGD(model.parameters(), lr=lr, momentum=0.9, weight_decay=wd)
    return opt, lr


def rng_states():
    return {'torch': torch.get_rng_state(), 'numpy': np.random.get_state(),
            'python': __import__('random').getstate()}


def set_rng_states(st):
    torch.set_rng_state(st['torch'])
    np.random.set_state(st['numpy'])
    __import__('random').setstate(st['python'])


# ---------------------------------------------------------------------------------------------
def select_dcn(impl):
    """Deformable-convolution kernel of the training process: 'gridsample' (default;
    dcn_fast.deform_conv2d_grid: grid_sample + 1x1 conv, same values and gradients as
    torchvision's deform_conv2d, tests/test_dcn_fast.py, ~2.5x less CPU on this machine) or
    'torchvision' (dcn.py as it is). Export runs in its own process and is not affected."""
    from . import dcn
    if not hasattr(dcn, '_torchvision_deform_conv2d_om'):
        dcn._torchvision_deform_conv2d_om = dcn.deform_conv2d_om
    if impl == 'gridsample':
        from .dcn_fast import deform_conv2d_grid
        dcn.deform_conv2d_om = deform_conv2d_grid
    else:
        dcn.deform_conv2d_om = dcn._torchvision_deform_conv2d_om


def prepare_data(args, input_size, log):
    """Scene discovery, split and caches. Returns (TrainSet, ValSet or None, split dict)."""
    cache_root = args.cache or os.path.join(args.out, 'cache')
    rendered = []
    for d in args.data:
        if os.path.isdir(d):
            rendered.extend(data.find_scenes(d))
        else:
            log(f'warning: {d}: no such folder, skipped')
    real_train, heldout = [], []
    if args.real:
        real_train, heldout = data.split_real_scenes(args.real, args.heldout, args.train_scenes)
    data.assert_not_heldout(rendered + real_train, heldout)
    split = {'real_train': real_train, 'heldout': heldout, 'rendered': rendered}
    log(f'data: {len(real_train)} real training scenes {[os.path.basename(s) for s in real_train]}, '
        f'{len(rendered)} rendered scenes, held out {[os.path.basename(s) for s in heldout]}')
    real_c, t1 = data.build_caches(real_train, cache_root, log=log)
    rend_c, t2 = data.build_caches(rendered, cache_root, log=log)
    aug = augment.AugmentConfig()
    if args.p_real is not None:
        aug.p_real_background = args.p_real
    ts = data.TrainSet(real_c, rend_c, (input_size, input_size), aug)
    log(f'data: {sum(len(c) for c in real_c)} real + {sum(len(c) for c in rend_c)} rendered frames, '
        f'{len(ts.bank)} cut-out objects; cache built in {t1 + t2:.1f} s')
    vs = data.ValSet(heldout, args.val_frames) if heldout and args.val_every > 0 else None
    return ts, vs, split


def train(args, model_factory=None, log=None):
    torch.set_num_threads(args.threads)
    import cv2
    cv2.setNumThreads(1)
    os.makedirs(args.out, exist_ok=True)
    log = log or Log(os.path.join(args.out, 'train.log'))
    last_path = os.path.join(args.out, 'last.pt')
    best_path = os.path.join(args.out, 'best.pt')
    stages = {'data_build_s': 0.0, 'training_s': 0.0, 'validation_s': 0.0, 'checkpoint_s': 0.0}

    from . import dcn as _dcn
    previous_dcn = _dcn.deform_conv2d_om
    select_dcn(args.dcn)
    try:
        return _train(args, model_factory, log, stages, last_path, best_path)
    finally:
        _dcn.deform_conv2d_om = previous_dcn


def _train(args, model_factory, log, stages, last_path, best_path):
    factory = model_factory or default_model_factory
    torch.manual_seed(args.seed)                      # the initial weights follow --seed
    model = factory(args.config, args.input_size)
    cfg = model.cfg
    cfg_dict = cfg.to_dict() if hasattr(cfg, 'to_dict') else None
    input_size = cfg.input_size
    opt, base_lr = make_optimizer(model, args)
    crit = YolactLoss(LossConfig(num_classes=cfg.num_classes))
    start_it, best_metric, history = 0, -1.0, []
    if args.resume and os.path.exists(last_path):
        ck = torch.load(last_path, map_location='cpu')
        if ck.get('config_name') != args.config:
            raise SystemExit(f'{last_path}: config {ck.get("config_name")} differs from '
                             f'--config {args.config}')
        model.load_state_dict(ck['model'])
        opt.load_state_dict(ck['optimizer'])
        start_it = ck['iteration']
        best_metric = ck.get('best_metric', -1.0)
        stages.update(ck.get('stages', {}))
        history = ck.get('history', [])
        set_rng_states(ck['rng'])
        log(f'resumed from {last_path} at iteration {start_it} '
            f'(trained {stages["training_s"] / 3600:.2f} h so far)')
    elif args.resume:
        log(f'--resume: no {last_path}, starting from scratch')

    t0 = time.time()
    ts, vs, split = prepare_data(args, input_size, log)
    stages['data_build_s'] += time.time() - t0
    atomic_json({k: v for k, v in split.items()}, os.path.join(args.out, 'split.json'))

    stop = {'flag': None}

    def on_signal(signum, frame):
        stop['flag'] = signum
        log(f'signal {signum}: checkpoint after this iteration')

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGTERM, signal.SIGINT)}

    session_train = 0.0

    def save(it):
        t = time.time()
        atomic_save({'model': model.state_dict(), 'optimizer': opt.state_dict(), 'iteration': it,
                     'config_name': args.config, 'config': cfg_dict,
                     'rng': rng_states(), 'stages': stages, 'best_metric': best_metric,
                     'history': history, 'args': vars(args)}, last_path)
        stages['checkpoint_s'] += time.time() - t
        write_timings(it)

    def write_timings(it):
        atomic_json({'stages_s': stages, 'iterations_done': it,
                     'train_s_per_iter': stages['training_s'] / it if it else None,
                     'session_s_per_iter': session_train / max(1, it - start_it) if it > start_it else None,
                     'batch': args.batch, 'threads': args.threads, 'input_size': input_size,
                     'config': args.config, 'best_metric': best_metric,
                     'updated': time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())},
                    os.path.join(args.out, 'timings.json'))

    def validate(it):
        nonlocal best_metric
        t = time.time()
        m = evaluate.evaluate(model, vs, args.val_score)
        dt = time.time() - t
        stages['validation_s'] += dt
        m['iteration'] = it
        history.append(m)
        with open(os.path.join(args.out, 'metrics.jsonl'), 'a') as f:
            f.write(json.dumps(m) + '\n')
        b = m['best']
        log(f'val it {it}: at score >= {args.val_score}: mIoU {m["mean_iou"]:.3f} '
            f'cls_acc {m["class_acc"]:.3f} prec {m["precision"]:.3f} AP50 {m["ap50"]:.3f} '
            f'combined {m["combined"]:.3f} ({m["num_gt"]} gt, {m["num_pred"]} pred); '
            f'best at score >= {b["score_threshold"]}: mIoU {b["mean_iou"]:.3f} '
            f'cls_acc {b["class_acc"]:.3f} prec {b["precision"]:.3f} combined {b["combined"]:.3f} '
            f'({dt:.1f} s)')
        if b['combined'] > best_metric:
            best_metric = b['combined']
            t2 = time.time()
            atomic_save({'model': model.state_dict(), 'iteration': it, 'config_name': args.config,
                         'config': cfg_dict, 'metrics': m}, best_path)
            stages['checkpoint_s'] += time.time() - t2
            log(f'best.pt <- iteration {it} (combined {best_metric:.3f} at score >= '
                f'{b["score_threshold"]})')

    # batch k depends only on (seed, k); with --prefetch, batch k+1 is built in a thread while
    # step k runs (cv2 / numpy release the GIL), which changes nothing but the timing
    pool = ThreadPoolExecutor(max_workers=1) if args.prefetch else None
    pending = {}

    def build(k):
        return ts.batch(np.random.default_rng([args.seed, k]), args.batch)

    def next_batch(k):
        fut = pending.pop(k, None)
        b = fut.result() if fut is not None else build(k)
        pending.clear()
        if pool is not None and k + 1 < args.iters:
            pending[k + 1] = pool.submit(build, k + 1)
        return b

    last_ckpt = time.time()
    avg = {}
    win_t, win_c, win_n = 0.0, 0.0, 0
    it = start_it
    model.train()
    try:
        while it < args.iters and stop['flag'] is None:
            t = time.time()
            c = time.process_time()
            lr = lr_at(it, args, base_lr)
            for g in opt.param_groups:
                g['lr'] = lr
            images, targets, masks, crowds = next_batch(it)
            torch.manual_seed(args.seed * 1000003 + it)
            model.train()
            preds = model(images)
            losses = crit(preds, targets, masks, crowds, getattr(model, 'maskiou_net', None))
            loss = sum(losses.values())
            opt.zero_grad(set_to_none=True)
            if torch.isfinite(loss):
                loss.backward()
                if args.clip > 0:
                    torch.nn.utils.clip_grad_norm_(model.parameters(), args.clip)
                opt.step()
            else:
                log(f'it {it}: non-finite loss {loss.item()}, step skipped')
            it += 1
            dt = time.time() - t
            stages['training_s'] += dt
            session_train += dt
            win_t += dt
            win_c += time.process_time() - c
            win_n += 1
            for k, v in losses.items():
                avg[k] = 0.9 * avg.get(k, float(v)) + 0.1 * float(v)
            if it % args.log_every == 0 or it == start_it + 1 or it == args.iters:
                sp = win_t / max(win_n, 1)
                eta = (args.iters - it) * sp
                ls = ' '.join(f'{k} {avg[k]:.3f}' for k in sorted(avg))
                log(f'it {it}/{args.iters} loss {float(loss):.3f} [{ls}] lr {lr:.2e} '
                    f'{1 / sp:.3f} it/s ({sp:.2f} s/it, {win_c / max(win_n, 1):.1f} CPU-s/it, '
                    f'load {os.getloadavg()[0]:.1f}) ETA {eta / 3600:.2f} h')
                win_t, win_c, win_n = 0.0, 0.0, 0
            if vs is not None and args.val_every > 0 and it % args.val_every == 0:
                validate(it)
            if time.time() - last_ckpt > args.ckpt_minutes * 60:
                save(it)
                last_ckpt = time.time()
            if args.max_minutes and session_train > args.max_minutes * 60:
                log(f'--max-minutes {args.max_minutes} reached')
                break
    finally:
        if pool is not None:
            pool.shutdown(wait=True, cancel_futures=True)
        save(it)
        for s, h in old.items():
            signal.signal(s, h)
    if it >= args.iters and vs is not None and (not history or history[-1]['iteration'] != it):
        validate(it)
        save(it)
    log(f'stopped at iteration {it}: ' + ', '.join(f'{k} {v:.1f}' for k, v in stages.items()))
    args.stopped_by_signal = stop['flag']
    return it


def main(argv=None):
    """Exit status 0 when --iters or --max-minutes is reached, 128 + signal number when
    SIGTERM / SIGINT stopped the run (after its checkpoint)."""
    args = parse_args(argv)
    train(args)
    if getattr(args, 'stopped_by_signal', None):
        sys.exit(128 + int(args.stopped_by_signal))


if __name__ == '__main__':
    main()
