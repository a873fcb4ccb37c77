"""Training data in the YCB-Video layout: discovery, the scene split, decoded-frame caches and
the batch sampler.

A scene folder holds NNNNNN-color.png, NNNNNN-label.png (8-bit class id per pixel, 0 =
background; class ids 1..21 are the sorted folders of models/, each class at most once per
frame, so the class id is also the instance id) and NNNNNN-meta.mat.

Sources: rendered scenes from `objrecon synth` (same layout) and the real ../shared YCB-Video
scenes minus the held-out ones (split by scene, see `split_real_scenes`).

Every scene is decoded once into a cache folder (<cache>/<scene key>/): `images.npy` [N, h, w, 3]
uint8 RGB and `labels.npy` [N, h, w] uint8 class ids, at the cache resolution (default 512x384,
the 4:3 aspect of the frames), plus `index.json` (frame ids and the instances that survive the
minimum-area filter, measured at full resolution). The arrays are opened as read-only memmaps,
so PNG decoding never competes with the network for the two cores.
"""
import hashlib
import json
import os
import shutil
import sys
import time

import cv2
import numpy as np
import torch

from . import augment

MEAN_BGR = np.array([103.94, 116.78, 123.68], np.float32)
STD_BGR = np.array([57.38, 57.12, 58.40], np.float32)
DEFAULT_CACHE_SIZE = (384, 512)     # (h, w)
MIN_AREA_FULLRES = 50               # instances with fewer visible pixels (640x480) are ignored


# ---------------------------------------------------------------------------------------------
# discovery
# ---------------------------------------------------------------------------------------------
def list_frames(scene_dir):
    """Frame ids (the NNNNNN prefixes) with both a colour and a label image, sorted."""
    ids = []
    for name in sorted(os.listdir(scene_dir)):
        if name.endswith('-color.png'):
            fid = name[:-len('-color.png')]
            if os.path.exists(os.path.join(scene_dir, fid + '-label.png')):
                ids.append(fid)
    return ids


def is_scene(path):
    return os.path.isdir(path) and len(list_frames(path)) > 0


def find_scenes(root):
    """Scene folders at or below root (a scene itself, or a folder of scenes, recursively);
    `models*` folders are skipped."""
    root = os.path.abspath(root)
    if is_scene(root):
        return [root]
    out = []
    if not os.path.isdir(root):
        return out
    for name in sorted(os.listdir(root)):
        p = os.path.join(root, name)
        if os.path.isdir(p) and not name.startswith('models'):
            out.extend(find_scenes(p))
    return out


def class_names(root):
    """Sorted folder names of models/ in or beside root (the YCB-Video class names, id = index+1)."""
    root = os.path.abspath(root)
    for cand in (os.path.join(root, 'models'), os.path.join(os.path.dirname(root), 'models')):
        if os.path.isdir(cand):
            return sorted(d for d in os.listdir(cand) if os.path.isdir(os.path.join(cand, d)))
    raise FileNotFoundError(f'{root}: no models/ folder with the class names')


def split_real_scenes(real_root, heldout=('0002',), train=None):
    """The by-scene split of the real frames. Returns (train_dirs, heldout_dirs). `heldout`
    names scene folders (basenames) never used for training; `train`, when given, restricts the
    training scenes to these names. A scene listed in both is an error."""
    heldout = [h for h in (heldout or []) if h]
    scenes = [s for s in find_scenes(real_root)]
    names = {os.path.basename(s): s for s in scenes}
    for h in heldout:
        if h not in names:
            raise FileNotFoundError(f'{real_root}: held-out scene {h} not found')
    if train:
        overlap = set(train) & set(heldout)
        if overlap:
            raise ValueError(f'scenes both in training and held out: {sorted(overlap)}')
        missing = [t for t in train if t not in names]
        if missing:
            raise FileNotFoundError(f'{real_root}: training scenes {missing} not found')
        tr = [names[t] for t in train]
    else:
        tr = [s for s in scenes if os.path.basename(s) not in heldout]
    return tr, [names[h] for h in heldout]


def assert_not_heldout(dirs, heldout_dirs):
    """Refuse any training source that is (or lies inside) a held-out scene."""
    hs = [os.path.realpath(h) for h in heldout_dirs]
    for d in dirs:
        rd = os.path.realpath(d)
        for h in hs:
            if rd == h or rd.startswith(h + os.sep):
                raise ValueError(f'{d}: held-out scene used as a training source')


# ---------------------------------------------------------------------------------------------
# decoding
# ---------------------------------------------------------------------------------------------
def read_frame(scene_dir, fid):
    """(rgb uint8 [H, W, 3], label uint8 [H, W])."""
    cpath = os.path.join(scene_dir, fid + '-color.png')
    lpath = os.path.join(scene_dir, fid + '-label.png')
    bgr = cv2.imread(cpath, cv2.IMREAD_COLOR)
    if bgr is None:
        raise IOError(f'{cpath}: cannot read')
    label = cv2.imread(lpath, cv2.IMREAD_UNCHANGED)
    if label is None:
        raise IOError(f'{lpath}: cannot read')
    if label.ndim == 3:
        label = label[..., 0]
    if label.dtype != np.uint8:
        label = label.astype(np.uint8)
    if label.shape != bgr.shape[:2]:
        raise ValueError(f'{lpath}: size {label.shape} differs from the colour image')
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), label


def label_instances(label, min_area=MIN_AREA_FULLRES):
    """Class ids present with at least min_area pixels, sorted."""
    counts = np.bincount(label.ravel(), minlength=256)
    return [int(c) for c in np.nonzero(counts)[0] if c > 0 and counts[c] >= min_area]


def clean_label(label, min_area=MIN_AREA_FULLRES):
    """Label with the tiny instances set to background."""
    keep = np.zeros(256, np.uint8)
    for c in label_instances(label, min_area):
        keep[c] = c
    return keep[label]


def _scene_key(scene_dir, fids, size, min_area):
    h = hashlib.sha1()
    h.update(os.path.realpath(scene_dir).encode())
    h.update(repr((size, min_area)).encode())
    for f in fids:
        st = os.stat(os.path.join(scene_dir, f + '-color.png'))
        sl = os.stat(os.path.join(scene_dir, f + '-label.png'))
        h.update(f'{f}:{st.st_size}:{int(st.st_mtime)}:{sl.st_size}:{int(sl.st_mtime)}'.encode())
    return os.path.basename(os.path.normpath(scene_dir)) + '-' + h.hexdigest()[:12]


def _pid_alive(pid):
    try:
        os.kill(int(pid), 0)
    except (ValueError, ProcessLookupError):
        return False
    except PermissionError:
        return True
    return True


class SceneCache:
    """Decoded frames of one scene at the cache resolution, as read-only memmaps."""

    def __init__(self, path):
        self.path = path
        with open(os.path.join(path, 'index.json')) as f:
            self.index = json.load(f)
        self.images = np.load(os.path.join(path, 'images.npy'), mmap_mode='r')
        self.labels = np.load(os.path.join(path, 'labels.npy'), mmap_mode='r')
        self.scene = self.index['scene']
        self.fids = self.index['frames']
        self.instances = self.index['instances']   # per frame: [[class, area_cache, x1,y1,x2,y2]]

    def __len__(self):
        return len(self.fids)

    @staticmethod
    def build_or_open(scene_dir, cache_root, size=DEFAULT_CACHE_SIZE, min_area=MIN_AREA_FULLRES,
                      log=print):
        fids = list_frames(scene_dir)
        key = _scene_key(scene_dir, fids, size, min_area)
        path = os.path.join(cache_root, key)
        if os.path.exists(os.path.join(path, 'index.json')):
            return SceneCache(path), 0.0
        t0 = time.time()
        os.makedirs(cache_root, exist_ok=True)
        tmp = path + f'.tmp{os.getpid()}'
        for old in os.listdir(cache_root):             # left by an interrupted build
            if old.startswith(key + '.tmp') and not _pid_alive(old[len(key) + 4:]):
                shutil.rmtree(os.path.join(cache_root, old), ignore_errors=True)
        shutil.rmtree(tmp, ignore_errors=True)
        os.makedirs(tmp)
        h, w = size
        n = len(fids)
        images = np.lib.format.open_memmap(os.path.join(tmp, 'images.npy'), 'w+', np.uint8, (n, h, w, 3))
        labels = np.lib.format.open_memmap(os.path.join(tmp, 'labels.npy'), 'w+', np.uint8, (n, h, w))
        insts = []
        full_size = None
        step = max(1, n // 10)
        for i, fid in enumerate(fids):
            rgb, lab = read_frame(scene_dir, fid)
            full_size = lab.shape
            lab = clean_label(lab, min_area)
            images[i] = cv2.resize(rgb, (w, h), interpolation=cv2.INTER_AREA)
            small = cv2.resize(lab, (w, h), interpolation=cv2.INTER_NEAREST)
            labels[i] = small
            fr = []
            for c in label_instances(lab, min_area):
                ys, xs = np.nonzero(small == c)
                if len(xs) == 0:
                    continue
                fr.append([c, int(len(xs)), int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1])
            insts.append(fr)
            if (i + 1) % step == 0 or i + 1 == n:
                el = time.time() - t0
                log(f'cache {os.path.basename(scene_dir)}: {i + 1}/{n} frames '
                    f'({(i + 1) / max(el, 1e-6):.1f} frames/s)')
        images.flush()
        labels.flush()
        del images, labels
        with open(os.path.join(tmp, 'index.json'), 'w') as f:
            json.dump({'scene': os.path.realpath(scene_dir), 'frames': fids, 'size': [h, w],
                       'full_size': list(full_size) if full_size else None,
                       'min_area': min_area, 'instances': insts}, f)
        if os.path.exists(path):
            shutil.rmtree(path)
        os.rename(tmp, path)
        return SceneCache(path), time.time() - t0


def build_caches(scene_dirs, cache_root, size=DEFAULT_CACHE_SIZE, min_area=MIN_AREA_FULLRES, log=print):
    """Open (building where needed) the caches of scene_dirs; returns (caches, seconds spent)."""
    caches, spent = [], 0.0
    for s in scene_dirs:
        c, t = SceneCache.build_or_open(s, cache_root, size, min_area, log)
        caches.append(c)
        spent += t
    return caches, spent


# ---------------------------------------------------------------------------------------------
# network input
# ---------------------------------------------------------------------------------------------
def to_network_input(rgb):
    """RGB uint8 [H, W, 3] at the network size -> normalised BGR float tensor [3, H, W]."""
    bgr = rgb[..., ::-1].astype(np.float32)
    x = (bgr - MEAN_BGR) / STD_BGR
    return torch.from_numpy(np.ascontiguousarray(x.transpose(2, 0, 1)))


def targets_from_instances(inst, classes):
    """Instance map [H, W] (0 = none, k = instance k) + classes (class id of instance k at
    position k-1, 0 = dropped) -> (targets [n, 5] float: x1,y1,x2,y2 relative, 0-based class
    index; masks [n, H, W] float)."""
    h, w = inst.shape
    boxes, masks = [], []
    for k, c in enumerate(classes, start=1):
        if c <= 0:
            continue
        m = inst == k
        ys, xs = np.nonzero(m)
        if len(xs) == 0:
            continue
        boxes.append([xs.min() / w, ys.min() / h, (xs.max() + 1) / w, (ys.max() + 1) / h, c - 1])
        masks.append(m)
    if not boxes:
        return torch.zeros(0, 5), torch.zeros(0, h, w)
    return (torch.tensor(boxes, dtype=torch.float32),
            torch.from_numpy(np.stack(masks).astype(np.float32)))


# ---------------------------------------------------------------------------------------------
# the sampler
# ---------------------------------------------------------------------------------------------
class TrainSet:
    """All training frames (real and rendered caches) and the copy-paste object bank.

    `sample(rng)` draws one augmented training image; `batch(rng, n)` stacks n of them into
    (images [n, 3, S, S], targets list, masks list, num_crowds list). The draws depend on rng
    alone, so seeding rng by iteration makes a resumed run repeat the same batches."""

    def __init__(self, real_caches, rendered_caches, input_size=(384, 384), aug=None,
                 min_area_out=25):
        self.real = list(real_caches)
        self.rendered = list(rendered_caches)
        self.input_size = tuple(input_size)
        self.aug = aug if aug is not None else augment.AugmentConfig()
        self.min_area_out = min_area_out
        self.frames = [(c, i, True) for c in self.real for i in range(len(c))] + \
                      [(c, i, False) for c in self.rendered for i in range(len(c))]
        if not self.frames:
            raise ValueError('no training frames')
        self.real_idx = [k for k, f in enumerate(self.frames) if f[2]]
        self.rend_idx = [k for k, f in enumerate(self.frames) if not f[2]]
        self.bank = augment.ObjectBank(self.frames, min_area=self.aug.paste_min_area)

    def __len__(self):
        return len(self.frames)

    def frame(self, k):
        c, i, _ = self.frames[k]
        return np.asarray(c.images[i]), np.asarray(c.labels[i])

    def sample(self, rng):
        a = self.aug
        use_real = self.real_idx and (not self.rend_idx or rng.random() < a.p_real_background)
        pool = self.real_idx if use_real else self.rend_idx
        k = pool[int(rng.integers(len(pool)))]
        img, lab = self.frame(k)
        inst, classes = augment.label_to_instances(lab)
        img = img.copy()
        p_paste = a.p_paste_real if use_real else a.p_paste_rendered
        if len(self.bank) and rng.random() < p_paste:
            n = int(rng.integers(a.paste_min, a.paste_max + 1))
            img, inst, classes = augment.copy_paste(img, inst, classes, self.bank, rng, n, a,
                                                    exclude_frame=k)
        img, inst, classes = augment.augment(img, inst, classes, rng, a, self.input_size,
                                             self.min_area_out)
        return img, inst, classes

    def batch(self, rng, n):
        imgs, tg, ms = [], [], []
        for _ in range(n):
            img, inst, classes = self.sample(rng)
            t, m = targets_from_instances(inst, classes)
            imgs.append(to_network_input(img))
            tg.append(t)
            ms.append(m)
        return torch.stack(imgs), tg, ms, [0] * n


class ValSet:
    """Held-out frames for validation: the full RGB frames and their full-resolution ground
    truth (instances >= min_area px); num_frames evenly spaced frames per scene (0 = all)."""

    def __init__(self, scene_dirs, num_frames=10, min_area=MIN_AREA_FULLRES):
        self.items = []
        for s in scene_dirs:
            fids = list_frames(s)
            if num_frames and num_frames < len(fids):
                pick = np.linspace(0, len(fids) - 1, num_frames).round().astype(int)
                fids = [fids[i] for i in sorted(set(pick.tolist()))]
            for fid in fids:
                rgb, lab = read_frame(s, fid)
                lab = clean_label(lab, min_area)
                cls = label_instances(lab, min_area)
                self.items.append({
                    'scene': os.path.basename(s), 'fid': fid,
                    'rgb': rgb,
                    'gt_classes': cls,
                    'gt_masks': np.stack([lab == c for c in cls]) if cls else
                    np.zeros((0,) + lab.shape, bool),
                })

    def __len__(self):
        return len(self.items)


def log_to(stream=sys.stdout):
    def _log(msg):
        print(msg, file=stream, flush=True)
    return _log
