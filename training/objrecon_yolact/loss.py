"""The YOLACT++ training losses (as the official `MultiBoxLoss` with yolact_plus_base_config).

Keys of the returned dict:
  B  smooth-L1 on the encoded box offsets of the positives, x bbox_alpha (1.5)
  C  softmax cross-entropy over positives + hard negatives (OHEM 3:1), x conf_alpha (1)
  M  lincomb mask loss: BCE of crop(sigmoid(P C^T), gt box) against the gt mask down-sampled to
     the prototype size (bilinear, > 0.5), each mask's sum normalised by its gt box area
     ("emulate RoI pooling"), at most masks_to_train positives per image (re-weighted),
     x mask_alpha (6.125) / (mask_h * mask_w)
  S  semantic segmentation BCE (with logits) against the union of each class's masks at the
     segm resolution, / (h * w), x semantic_segmentation_alpha (1)
  I  mask-IoU loss: smooth-L1 between maskiou_net(cropped predicted masks) for the gt class and
     the IoU of the binarised predicted mask with the gt mask; gt masks of area <= 25 px at
     prototype size are discarded; x maskiou_alpha (25)
B, C, M and I are divided by the number of positives in the batch, S by the batch size.
"""
from dataclasses import dataclass

import torch
import torch.nn.functional as F

from . import box_utils


@dataclass
class LossConfig:
    num_classes: int = 22            # including background
    pos_threshold: float = 0.5
    neg_threshold: float = 0.4
    crowd_iou_threshold: float = 0.7
    negpos_ratio: int = 3
    bbox_alpha: float = 1.5
    conf_alpha: float = 1.0
    mask_alpha: float = 6.125
    masks_to_train: int = 100
    semantic_segmentation_alpha: float = 1.0
    maskiou_alpha: float = 25.0
    discard_mask_area: float = 5 * 5
    maskiou_l2: bool = False         # official: smooth-L1
    maskiou_detach: bool = False     # official: gradients reach the prototypes


class YolactLoss(torch.nn.Module):
    def __init__(self, cfg=None, **kw):
        super().__init__()
        self.cfg = cfg or LossConfig(**kw)

    def forward(self, predictions, targets, masks, num_crowds=None, maskiou_net=None):
        """predictions: the official training dict (loc [B,P,4], conf [B,P,C] logits,
        mask [B,P,k] tanh coefficients, priors [P,4], proto [B,h,w,k], segm [B,C-1,hs,ws]).
        targets: list of [n, 5] tensors (x1, y1, x2, y2 relative, 0-based class index);
        masks: list of [n, H, W] float tensors (0/1) at the network input resolution;
        num_crowds: list of ints, crowd annotations are the last ones of each image."""
        cfg = self.cfg
        loc_data = predictions['loc']
        conf_data = predictions['conf']
        mask_data = predictions['mask']
        priors = predictions['priors'].detach().to(loc_data.dtype)
        proto_data = predictions['proto']
        bsz, num_priors = loc_data.shape[:2]
        if num_crowds is None:
            num_crowds = [0] * bsz

        loc_t = loc_data.new_zeros(bsz, num_priors, 4)
        conf_t = torch.zeros(bsz, num_priors, dtype=torch.long)
        idx_t = torch.zeros(bsz, num_priors, dtype=torch.long)
        gt_box_t = loc_data.new_zeros(bsz, num_priors, 4)
        truths_l, labels_l, masks_l = [], [], []
        with torch.no_grad():
            for b in range(bsz):
                t = targets[b].to(loc_data.dtype)
                m = masks[b]
                nc = int(num_crowds[b])
                crowd = None
                if nc > 0:
                    crowd = t[-nc:, :4]
                    t, m = t[:-nc], m[:-nc]
                truths, labels = t[:, :4], t[:, 4].long()
                lt, ct, it = box_utils.match(truths, labels, priors, cfg.pos_threshold,
                                             cfg.neg_threshold, crowd, cfg.crowd_iou_threshold)
                loc_t[b], conf_t[b], idx_t[b] = lt, ct, it
                if truths.numel():
                    gt_box_t[b] = truths[it]
                truths_l.append(truths)
                labels_l.append(labels)
                masks_l.append(m)

        pos = conf_t > 0
        total_pos = max(int(pos.sum()), 1)
        losses = {}
        losses['B'] = F.smooth_l1_loss(loc_data[pos], loc_t[pos], reduction='sum') * cfg.bbox_alpha
        mask_loss, maskiou_targets = self.lincomb_mask_loss(pos, idx_t, mask_data, proto_data,
                                                            masks_l, gt_box_t, labels_l)
        losses['M'] = mask_loss
        losses['C'] = self.ohem_conf_loss(conf_data, conf_t, pos)
        if maskiou_net is not None and maskiou_targets is not None:
            losses['I'] = self.mask_iou_loss(maskiou_net, maskiou_targets)
        if predictions.get('segm') is not None:
            losses['S'] = self.semantic_segmentation_loss(predictions['segm'], masks_l, labels_l)
        for k in list(losses):
            losses[k] = losses[k] / (bsz if k == 'S' else total_pos)
        return losses

    # -- confidence ---------------------------------------------------------------------------
    def ohem_conf_loss(self, conf_data, conf_t, pos):
        cfg = self.cfg
        bsz, num_priors, nc = conf_data.shape
        flat = conf_data.reshape(-1, nc)
        with torch.no_grad():
            # background "loss" of every prior: logsumexp - conf[0] (= -log softmax[0])
            mining = (torch.logsumexp(flat, dim=1) - flat[:, 0]).view(bsz, num_priors)
            mining[pos] = 0
            mining[conf_t < 0] = 0
            _, order = mining.sort(dim=1, descending=True)
            _, rank = order.sort(dim=1)
            num_pos = pos.long().sum(dim=1, keepdim=True)
            num_neg = torch.clamp(cfg.negpos_ratio * num_pos, max=num_priors - 1)
            neg = rank < num_neg
            neg[pos] = False
            neg[conf_t < 0] = False
            sel = pos | neg
        loss = F.cross_entropy(conf_data[sel], conf_t[sel], reduction='sum')
        return loss * cfg.conf_alpha

    # -- masks --------------------------------------------------------------------------------
    def lincomb_mask_loss(self, pos, idx_t, mask_data, proto_data, masks_l, gt_box_t, labels_l):
        cfg = self.cfg
        mask_h, mask_w = proto_data.shape[1:3]
        loss_m = proto_data.new_zeros(())
        iou_inputs, iou_targets, iou_labels = [], [], []
        for b in range(mask_data.size(0)):
            cur_pos = pos[b]
            if not bool(cur_pos.any()) or masks_l[b].shape[0] == 0:
                continue
            with torch.no_grad():
                down = F.interpolate(masks_l[b][None].float(), (mask_h, mask_w), mode='bilinear',
                                     align_corners=False)[0]
                down = down.gt(0.5).to(proto_data.dtype).permute(1, 2, 0).contiguous()  # h,w,n
            pos_idx = idx_t[b, cur_pos]
            pos_box = gt_box_t[b, cur_pos]
            coef = mask_data[b, cur_pos]
            old_num = coef.size(0)
            if old_num > cfg.masks_to_train:
                select = torch.randperm(old_num)[:cfg.masks_to_train]
                coef, pos_idx, pos_box = coef[select], pos_idx[select], pos_box[select]
            num = coef.size(0)
            mask_t = down[:, :, pos_idx]
            label_t = labels_l[b][pos_idx]
            pred = torch.sigmoid(proto_data[b] @ coef.t())           # h, w, num
            pred = box_utils.crop(pred, pos_box)
            pre = F.binary_cross_entropy(pred.clamp(0, 1), mask_t, reduction='none')
            cs = box_utils.center_size(pos_box)
            box_w = cs[:, 2] * mask_w
            box_h = cs[:, 3] * mask_h
            pre = pre.sum(dim=(0, 1)) / box_w / box_h * (mask_h * mask_w)
            if old_num > num:
                pre = pre * (old_num / num)
            loss_m = loss_m + pre.sum()

            area = mask_t.sum(dim=(0, 1))
            keep = area > cfg.discard_mask_area
            if bool(keep.any()):
                pm = pred[:, :, keep]
                if cfg.maskiou_detach:
                    pm = pm.detach()
                iou_inputs.append(pm.permute(2, 0, 1).contiguous().unsqueeze(1))
                with torch.no_grad():
                    iou_targets.append(box_utils.elemwise_mask_iou(pm.gt(0.5).to(pm.dtype),
                                                                   mask_t[:, :, keep]))
                iou_labels.append(label_t[keep])
        loss_m = loss_m * cfg.mask_alpha / mask_h / mask_w
        if not iou_inputs:
            return loss_m, None
        return loss_m, (torch.cat(iou_inputs), torch.cat(iou_targets), torch.cat(iou_labels))

    def mask_iou_loss(self, maskiou_net, targets):
        inputs, iou_t, label_t = targets
        iou_p = maskiou_net(inputs)
        iou_p = iou_p.gather(1, label_t[:, None]).view(-1)
        if self.cfg.maskiou_l2:
            loss = F.mse_loss(iou_p, iou_t, reduction='sum')
        else:
            loss = F.smooth_l1_loss(iou_p, iou_t, reduction='sum')
        return loss * self.cfg.maskiou_alpha

    # -- semantic segmentation ----------------------------------------------------------------
    def semantic_segmentation_loss(self, segm, masks_l, labels_l):
        bsz, ncls, h, w = segm.shape
        loss = segm.new_zeros(())
        for b in range(bsz):
            with torch.no_grad():
                target = torch.zeros_like(segm[b])
                if masks_l[b].shape[0]:
                    down = F.interpolate(masks_l[b][None].float(), (h, w), mode='bilinear',
                                         align_corners=False)[0].gt(0.5).to(segm.dtype)
                    for j in range(down.shape[0]):
                        c = int(labels_l[b][j])
                        target[c] = torch.max(target[c], down[j])
            loss = loss + F.binary_cross_entropy_with_logits(segm[b], target, reduction='sum')
        return loss / h / w * self.cfg.semantic_segmentation_alpha
