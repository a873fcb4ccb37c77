"""The training loop: schedule, metrics, checkpoints, SIGTERM and exact resume."""
import os
os.environ.setdefault('OMP_WAIT_POLICY', 'PASSIVE')  # idle OpenMP threads sleep (shared cores)
import json
import signal
import sys

import numpy as np
import pytest
import torch

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..'))
sys.path.insert(0, os.path.dirname(__file__))
from objrecon_yolact import evaluate, train  # noqa: E402
from test_data import make_scene  # noqa: E402
from test_loss import TinyYolact  # noqa: E402


# ------------------------------------------------------------------------------- schedule
def test_lr_schedule():
    a = train.parse_args(['--out', 'x', '--iters', '1000', '--warmup', '100'])
    assert train.lr_at(0, a, 1.0) == pytest.approx(0.1)
    assert train.lr_at(50, a, 1.0) == pytest.approx(0.55)
    assert train.lr_at(100, a, 1.0) == pytest.approx(1.0)
    assert train.lr_at(550, a, 1.0) == pytest.approx(0.02 + 0.98 * 0.5)
    assert train.lr_at(1000, a, 1.0) == pytest.approx(0.02)
    a = train.parse_args(['--out', 'x', '--iters', '1000', '--warmup', '0', '--schedule', 'step'])
    assert [train.lr_at(i, a, 1.0) for i in (0, 699, 700, 900)] == \
        pytest.approx([1.0, 1.0, 0.1, 0.01])


# ------------------------------------------------------------------------------- metrics
def _m(rect, shape=(10, 10)):
    m = np.zeros(shape, bool)
    y0, y1, x0, x1 = rect
    m[y0:y1, x0:x1] = True
    return m


def test_metrics_hand_case():
    gt_a, gt_b = _m((0, 4, 0, 4)), _m((5, 10, 5, 10))           # 16 px, 25 px
    preds = [
        {'class_id': 1, 'score': 0.9, 'mask': _m((0, 4, 0, 2))},   # IoU 0.5 with A, right class
        {'class_id': 3, 'score': 0.8, 'mask': _m((5, 10, 5, 10))},  # IoU 1 with B, wrong class
        {'class_id': 2, 'score': 0.7, 'mask': _m((0, 2, 6, 10))},   # no match
        {'class_id': 2, 'score': 0.1, 'mask': _m((5, 10, 5, 10))},  # below threshold: AP only
    ]
    m = evaluate.compute_metrics([([1, 2], np.stack([gt_a, gt_b]), preds)], score_threshold=0.3)
    assert m['mean_iou'] == pytest.approx(0.75)
    assert m['class_acc'] == pytest.approx(0.5)
    assert m['precision'] == pytest.approx(2 / 3)
    # class 1: one TP at rank 1 -> AP 1; class 2: FP (0.7) then TP (0.1) -> precision 0.5 at
    # recall 1 -> AP 0.5; class 3 has no GT. mean 0.75
    assert m['ap50'] == pytest.approx(0.75)
    assert m['combined'] == pytest.approx((0.75 + 0.5 + 2 / 3 + 0.75) / 4)
    pc = m['per_class']
    assert pc['1']['mean_iou'] == pytest.approx(0.5) and pc['1']['class_acc'] == 1.0
    assert pc['2']['confused_with'] == 3 and pc['2']['ap50'] == pytest.approx(0.5)


def test_threshold_sweep_picks_best_combined():
    gt = _m((0, 4, 0, 4))
    preds = [{'class_id': 1, 'score': 0.12, 'mask': _m((0, 4, 0, 4))},    # right, low score
             {'class_id': 2, 'score': 0.08, 'mask': _m((6, 9, 6, 9))}]    # false positive
    frames = [([1], gt[None], preds)]
    res, best = evaluate.sweep_thresholds(frames, (0.05, 0.1, 0.2))
    assert [r['precision'] for r in res] == [0.5, 1.0, 0.0]
    assert best['score_threshold'] == 0.1 and best['mean_iou'] == 1.0 and best['class_acc'] == 1.0


def test_metrics_no_predictions():
    m = evaluate.compute_metrics([([1], _m((0, 4, 0, 4))[None], [])])
    assert m['mean_iou'] == 0 and m['precision'] == 0 and m['ap50'] == 0


def test_average_precision_hand_case():
    assert evaluate.average_precision([1, 0, 1], [0.9, 0.8, 0.7], 2) == pytest.approx(
        (51 * 1.0 + 50 * (2 / 3)) / 101)
    assert evaluate.average_precision([], [], 3) == 0.0
    assert evaluate.average_precision([1], [0.5], 0) is None


# ------------------------------------------------------------------------------- training loop
@pytest.fixture
def root(tmp_path):
    r = tmp_path / 'ycbv'
    for i, s in enumerate(('0000', '0001', '0002')):
        make_scene(str(r / s), frames=3, size=(96, 128), seed=i)
    return str(r)


def tiny_factory(stop_at=None):
    from objrecon_yolact.config import get_config
    calls = {'n': 0}

    def factory(name, input_size=None):
        torch.manual_seed(0)
        net = TinyYolact(num_classes=22, size=128, cfg=get_config(name, input_size=128))
        if stop_at is not None:
            def hook(mod, inp, out):
                if mod.training:
                    calls['n'] += 1
                    if calls['n'] == stop_at:
                        os.kill(os.getpid(), signal.SIGTERM)
            net.register_forward_hook(hook)
        return net
    return factory


def _args(root, out, iters, resume=False, val_every=0, prefetch=1):
    a = ['--real', root, '--heldout', '0002', '--out', out, '--iters', str(iters), '--batch', '2',
         '--threads', '2', '--warmup', '2', '--val-every', str(val_every), '--val-frames', '2',
         '--log-every', '1', '--cache', os.path.join(os.path.dirname(out), 'cache'),
         '--prefetch', str(prefetch)]
    return train.parse_args(a + (['--resume'] if resume else []))


def test_train_checkpoints_validation_and_timings(root, tmp_path):
    out = str(tmp_path / 'run')
    it = train.train(_args(root, out, 3, val_every=2), tiny_factory(), log=lambda m: None)
    assert it == 3
    for f in ('last.pt', 'best.pt', 'timings.json', 'split.json', 'metrics.jsonl'):
        assert os.path.exists(os.path.join(out, f)), f
    t = json.load(open(os.path.join(out, 'timings.json')))
    assert t['iterations_done'] == 3 and t['stages_s']['training_s'] > 0
    assert set(t['stages_s']) >= {'data_build_s', 'training_s', 'validation_s', 'checkpoint_s'}
    split = json.load(open(os.path.join(out, 'split.json')))
    assert [os.path.basename(s) for s in split['heldout']] == ['0002']
    assert all(os.path.basename(s) != '0002' for s in split['real_train'])
    lines = [json.loads(l) for l in open(os.path.join(out, 'metrics.jsonl'))]
    assert [l['iteration'] for l in lines] == [2, 3]
    ck = torch.load(os.path.join(out, 'last.pt'))
    assert ck['iteration'] == 3 and ck['config']['input_size'] == 128
    assert set(ck['rng']) == {'torch', 'numpy', 'python'}
    # the evaluation CLI reads the checkpoint through export.load_checkpoint; the tiny stand-in is
    # not a Yolact, so only check the entry point parses and refuses a missing file
    with pytest.raises(FileNotFoundError):
        evaluate.main(['--checkpoint', os.path.join(out, 'none.pt'), '--real', root])


def test_sigterm_checkpoint_and_exact_resume(root, tmp_path):
    ref = str(tmp_path / 'ref')                        # uninterrupted, batches built in-line
    train.train(_args(root, ref, 4, prefetch=0), tiny_factory(), log=lambda m: None)
    run = str(tmp_path / 'run')
    a = _args(root, run, 4)
    it = train.train(a, tiny_factory(stop_at=2), log=lambda m: None)
    assert it == 2                                     # stopped by SIGTERM after iteration 2
    assert a.stopped_by_signal == signal.SIGTERM       # main() exits with 128 + 15
    assert torch.load(os.path.join(run, 'last.pt'))['iteration'] == 2
    it = train.train(_args(root, run, 4, resume=True), tiny_factory(), log=lambda m: None)
    assert it == 4
    a = torch.load(os.path.join(ref, 'last.pt'))
    b = torch.load(os.path.join(run, 'last.pt'))
    for k in a['model']:
        assert torch.equal(a['model'][k], b['model'][k]), k
    assert b['stages']['training_s'] > 0


def test_select_dcn_switches_the_training_kernel():
    from objrecon_yolact import dcn, dcn_fast
    try:
        train.select_dcn('gridsample')
        assert dcn.deform_conv2d_om is dcn_fast.deform_conv2d_grid
        layer = dcn.DCN(4, 3)
        with torch.no_grad():
            layer.conv_offset_mask.weight.normal_(0, 0.5)
        x = torch.randn(1, 4, 7, 7, generator=torch.Generator().manual_seed(0))
        y_fast = layer(x)
        train.select_dcn('torchvision')
        assert dcn.deform_conv2d_om is not dcn_fast.deform_conv2d_grid
        assert torch.allclose(layer(x), y_fast, atol=1e-5)
    finally:
        train.select_dcn('torchvision')


def test_train_script_parses_and_documents_itself():
    import subprocess
    script = os.path.join(os.path.dirname(__file__), '..', '..', 'scripts', 'train-yolact')
    assert subprocess.run(['bash', '-n', script]).returncode == 0
    out = subprocess.run(['bash', script, '--help'], capture_output=True, text=True)
    assert out.returncode == 0 and '--iters' in out.stdout and 'resum' in out.stdout
    bad = subprocess.run(['bash', script, '--no-such-option'], capture_output=True, text=True)
    assert bad.returncode == 1 and 'unknown option' in bad.stderr
