"""Losses, ICRF integration, model shapes, dataset plan and crops: the maths by hand."""

import numpy as np
import pytest
import torch
from tracer_bt.perception.dataset import HELD_OUT_FAMILIES, plan
from tracer_bt.perception.losses import (
    boundary_band,
    flow_sample,
    gradient_penalty,
    map_kl,
    scbr_loss,
    symmetric_kl,
)
from tracer_bt.perception.model import (
    AffordanceNet,
    Refiner,
    flow_heat,
    flow_state,
    icrf_integrate,
)
from tracer_bt.perception.provider import _paste
from tracer_bt.perception.samples import crop, crop_box


def _square(size=16, lo=4, hi=12):
    g = torch.zeros(1, 1, size, size)
    g[..., lo:hi, lo:hi] = 1.0
    return g


def test_boundary_band_is_the_border_ring():
    band = boundary_band(_square(), width=1)
    # dilated 6..13 (10 x 10 = 100 px) minus eroded 5..11 (6 x 6 = 36 px)
    assert band.sum().item() == 100 - 36
    assert band[0, 0, 8, 8] == 0 and band[0, 0, 4, 8] == 1 and band[0, 0, 3, 8] == 1


def test_gradient_penalty_zero_for_flat_maps_and_positive_on_edges():
    band = boundary_band(_square())
    assert gradient_penalty(torch.full((1, 1, 16, 16), 0.7), band).item() == pytest.approx(0.0)
    assert gradient_penalty(_square(), band).item() > 0.0


def test_gradient_penalty_is_an_expectation_over_the_whole_map():
    # a vertical step between columns 1 and 2; the band is the one pixel (1, 1): there the
    # x Sobel (divided by 8) reads (1 + 2 + 1) / 8 = 0.5 and the y Sobel 0, so the penalty is
    # 0.5^2 over the 16 pixels of the map (not over the band's one pixel: 0.25)
    prob = torch.zeros(1, 1, 4, 4)
    prob[..., 2:] = 1.0
    band = torch.zeros(1, 1, 4, 4)
    band[0, 0, 1, 1] = 1.0
    assert gradient_penalty(prob, band).item() == pytest.approx(0.25 / 16)


def test_scbr_keeps_the_gt_its_own_optimum():
    """Free logits started at a small soft GT blob (64 px, as the net's) stay on it under SCBR:
    with the boundary term averaged over the band's pixels they drifted to KLD 0.14 from it."""
    from tracer_bt.perception.metrics import kld

    yy, xx = torch.meshgrid(torch.arange(64.0), torch.arange(64.0), indexing="ij")
    gt = torch.exp(-((xx - 21) ** 2 + (yy - 32) ** 2) / (2 * 3.0**2))[None, None]
    gt = torch.where(gt > 0.02, gt, torch.zeros_like(gt))
    z = torch.logit(gt.clamp(1e-3, 1 - 1e-3)).requires_grad_(True)
    opt = torch.optim.Adam([z], lr=0.05)
    for _ in range(150):
        loss, _ = scbr_loss(z, z, gt)
        opt.zero_grad()
        loss.backward()
        opt.step()
    p = torch.sigmoid(z).detach()[0, 0].numpy()
    assert kld(p, gt[0, 0].numpy()) < 0.01


@pytest.mark.parametrize("form", ["pixel", "spatial"])
def test_symmetric_kl(form):
    a = torch.randn(2, 1, 8, 8)
    assert symmetric_kl(a, a, form).item() == pytest.approx(0.0, abs=1e-6)
    b = torch.randn(2, 1, 8, 8)
    ab, ba = symmetric_kl(a, b, form).item(), symmetric_kl(b, a, form).item()
    assert ab == pytest.approx(ba, rel=1e-5)
    assert symmetric_kl(a, b, form).item() > 0


def test_symmetric_kl_per_pixel_by_hand():
    # p = 0.5 (logit 0), q = 0.75 (logit ln 3): KL(p||q) = 0.5 ln(2/3) + 0.5 ln 2 = 0.143841,
    # KL(q||p) = 0.75 ln 1.5 + 0.25 ln 0.5 = 0.130812; their mean 0.137327 on every pixel
    p, q = torch.zeros(1, 1, 4, 4), torch.full((1, 1, 4, 4), float(np.log(3.0)))
    assert symmetric_kl(p, q, "pixel").item() == pytest.approx(0.137327, abs=1e-6)
    # a map only half of whose pixels differ: half the mean (an expectation over the pixels)
    q[..., :2] = 0.0
    assert symmetric_kl(p, q, "pixel").item() == pytest.approx(0.137327 / 2, abs=1e-6)
    with pytest.raises(ValueError, match="'pixel' or 'spatial'"):
        symmetric_kl(p, q, "channel")


def test_scbr_weights_are_inverse_to_supervision():
    gt = _square()
    logits = torch.randn(1, 1, 16, 16)
    bce, parts_bce = scbr_loss(logits, logits * 0.5, gt, scbr=False)
    assert set(parts_bce) == {"sup"}
    total, parts = scbr_loss(logits, logits * 0.5, gt, eps=1e-3)
    assert parts["lam"] == pytest.approx(1 / (parts["sup"] + 1e-3), rel=1e-5)
    expected = parts["sup"] + parts["lam"] * (0.1 * parts["con"] + 0.05 * parts["grad"])
    assert total.item() == pytest.approx(expected, rel=1e-5)
    assert bce.item() == pytest.approx(parts["sup"], rel=1e-6)


@pytest.mark.parametrize("space", ["prob", "logit"])
def test_flow_sample_matches_the_paper(space):
    gen = torch.Generator().manual_seed(0)
    x0 = torch.rand(3, 1, 8, 8) if space == "prob" else torch.randn(3, 1, 8, 8)
    gt = torch.rand(3, 1, 8, 8)
    noise = 0.01 if space == "prob" else 0.1
    v_tau, tau, x_t, t, a = flow_sample(x0, gt, gen, space=space, noise=noise)
    x1 = gt if space == "prob" else torch.logit(gt.clamp(1e-6, 1 - 1e-6)).clamp(-10, 10)
    tt, ta = t[:, None, None, None], tau[:, None, None, None]
    assert torch.allclose(x_t, (1 - tt) * x0 + tt * x1, atol=1e-6)
    v0 = (x1 - x0) - a  # a = (x1 - x0) - v0
    assert torch.allclose(v_tau, (1 - ta) * v0 + ta * (x1 - x0), atol=1e-5)
    assert v0.std().item() == pytest.approx(noise, rel=0.3)


def test_flow_target_keeps_the_gt_heat_inside_the_gt():
    """x1 as a heatmap (its sigmoid) must still be the GT: a 6 x 6 region of a 64 x 64 map.

    With the public code's clamp at 5 every background pixel keeps sigmoid(-5) = 0.0067, which is
    (4096 - 36) x 0.0067 = 27 against the region's 36: 43 % of the target's heat outside the GT
    (what the refiner learnt to reproduce); at 10 it is 0.5 %.
    """
    gt = torch.zeros(1, 1, 64, 64)
    gt[..., 20:26, 30:36] = 1.0
    x0 = torch.zeros_like(gt)

    def outside(clamp):
        _, _, x_t, t, _ = flow_sample(x0, gt, torch.Generator().manual_seed(0), clamp=clamp)
        heat = torch.sigmoid(x_t / t[:, None, None, None])  # x_t = t x1 from x0 = 0
        return (heat * (gt == 0)).sum().item() / heat.sum().item()

    assert outside(5.0) == pytest.approx(0.43, abs=0.01)
    assert outside(10.0) < 0.006


def test_flow_state_and_heat_stay_in_the_maps_space():
    logits = torch.tensor([-2.0, 0.0, 3.0])
    assert torch.allclose(flow_state(logits, "prob"), torch.sigmoid(logits))
    assert torch.equal(flow_state(logits, "logit"), logits)
    # a probability-space state is clipped to [0, 1], a logit one goes through the sigmoid
    x = torch.tensor([-0.2, 0.4, 1.3])
    assert torch.allclose(flow_heat(x, "prob"), torch.tensor([0.0, 0.4, 1.0]))
    assert torch.allclose(flow_heat(x, "logit"), torch.sigmoid(x))


class _ExactField(torch.nn.Module):
    """Returns the true acceleration for a known x0, x1 and the integrator's v0 (seed 0)."""

    def __init__(self, x0, x1):
        super().__init__()
        v0 = 0.1 * torch.randn(x0.shape, generator=torch.Generator().manual_seed(0))
        self.a = (x1 - x0) - v0
        self.calls = 0

    def forward(self, v, tau, x, t, features):
        self.calls += 1
        return self.a


@pytest.mark.parametrize("n, m", [(1, 1), (2, 2), (4, 3)])
def test_icrf_integration_reaches_the_target_with_the_exact_field(n, m):
    x0, x1 = torch.zeros(1, 1, 4, 4), torch.full((1, 1, 4, 4), 3.0)
    field = _ExactField(x0, x1)
    out = icrf_integrate(field, x0, torch.zeros(1, 2, 4, 4), outer=n, inner=m)
    assert torch.allclose(out, x1, atol=1e-5)
    assert field.calls == n * m


def test_model_shapes_and_size():
    net, ref = AffordanceNet(15, 15, (8, 16, 32)), Refiner(8)
    img, mask = torch.randn(2, 3, 32, 32), torch.ones(2, 1, 32, 32)
    p_img, p_sem, feats = net.streams(img, mask, torch.tensor([0, 3]), torch.tensor([1, 2]))
    assert p_img.shape == p_sem.shape == (2, 1, 32, 32) and feats.shape == (2, 8, 32, 32)
    a = ref(p_img, torch.rand(2), p_img, torch.rand(2), feats)
    assert a.shape == (2, 1, 32, 32)
    # the mask-guided stream sees image x mask: a zero mask gives a different map
    z = net.eval().streams(img, torch.zeros_like(mask), torch.tensor([0, 3]), torch.tensor([1, 2]))
    assert not torch.allclose(z[1], net.streams(img, mask, torch.tensor([0, 3]),
                                                torch.tensor([1, 2]))[1])  # fmt: skip


def test_plan_holds_out_texture_families_and_seeds():
    specs = plan(120, seed=1)
    assert {s.object_name for s in specs} == {s.object_name for s in plan(15)}  # all 15
    assert len({s.object_name for s in specs}) == 15
    train = [s for s in specs if s.split == "train"]
    assert train and not {s.family for s in train} & set(HELD_OUT_FAMILIES)
    held = [s for s in specs if s.split == "test_texture"]
    assert held and {s.family for s in held} <= set(HELD_OUT_FAMILIES)
    seeds = {s.seed for s in specs if s.split == "test_seed"}
    assert seeds and not seeds & {s.seed for s in train}
    assert plan(120, seed=1) == specs  # deterministic


def test_plan_rejects_bad_names():
    with pytest.raises(ValueError, match="did you mean 'towel'"):
        plan(3, objects=["towl"])
    with pytest.raises(ValueError, match="no such image file"):
        plan(3, textures=["/nonexistent.png"])


def test_crop_and_paste_round_trip():
    mask = np.zeros((48, 64), bool)
    mask[10:20, 30:50] = True
    box = crop_box(mask, margin=0.25, min_size=4)
    x0, y0, s = box
    assert s == 30 and x0 <= 30 and x0 + s >= 50 and y0 <= 10 and y0 + s >= 20
    heat = crop(mask.astype(np.float32), box, s)
    back = _paste(heat, box, mask.shape)
    assert np.array_equal(back > 0.5, mask)


def test_progress_bar_counts_and_ends_its_line():
    import io

    from tracer_bt.perception.progress import Progress

    out = io.StringIO()
    bar = Progress(4, "stage 1", done=2, stream=out)
    bar.update(sup=0.25)
    assert "3/4" in out.getvalue() and "sup=0.25" in out.getvalue()
    bar.update()
    assert out.getvalue().endswith("\n") and "4/4" in out.getvalue()


def test_refiner_can_cancel_per_pixel_noise():
    """a = (x1 - x0) - v0 holds -v0 at full resolution: the skip term can give it exactly."""
    ref = Refiner(4)
    with torch.no_grad():
        ref.net[-1].weight.zero_()
        ref.net[-1].bias.zero_()
        ref.skip.weight.copy_(torch.tensor([-1.0, 0.0]).view(1, 2, 1, 1))
        ref.skip.bias.zero_()
    v = torch.randn(2, 1, 16, 16)
    a = ref(v, torch.zeros(2), torch.randn(2, 1, 16, 16), torch.zeros(2), torch.zeros(2, 4, 16, 16))
    assert torch.allclose(a, -v)
    assert Refiner(4, skip=False).skip is None


def test_flow_target_is_the_exact_fields_form():
    """a = (x1 - x0) - v0 equals ((x1 - x0) - v_tau) / (1 - tau): the refiner's ``exact`` form."""
    gen = torch.Generator().manual_seed(3)
    x0, gt = torch.randn(4, 1, 8, 8), torch.rand(4, 1, 8, 8)
    v, tau, x_t, t, a = flow_sample(x0, gt, gen, tau_max=0.75)
    assert tau.max().item() <= 0.75
    x1 = torch.logit(gt.clamp(1e-6, 1 - 1e-6)).clamp(-10, 10)
    assert torch.allclose(a, ((x1 - x0) - v) / (1 - tau)[:, None, None, None], atol=1e-4)


def _constant_refiner(form, value):
    """A refiner whose network part outputs ``value`` everywhere (last layer and skip zeroed)."""
    ref = Refiner(4, form=form)
    with torch.no_grad():
        ref.net[-1].weight.zero_()
        ref.net[-1].bias.fill_(value)
        ref.skip.weight.zero_()
        ref.skip.bias.zero_()
    return ref


@pytest.mark.parametrize("n, m", [(1, 1), (2, 2), (4, 3)])
def test_exact_form_leaves_no_trace_of_v0(n, m):
    """u_theta = 2 everywhere: the state moves by exactly 2 from x0 whatever v0 and N x M are;
    the same output read as an acceleration keeps v0's noise in the map."""
    x0, feats = torch.zeros(1, 1, 8, 8), torch.zeros(1, 4, 8, 8)
    for noise in (0.0, 0.1, 1.0):
        out = icrf_integrate(_constant_refiner("exact", 2.0), x0, feats, n, m, noise=noise)
        assert torch.allclose(out, torch.full_like(x0, 2.0), atol=1e-5)
    accel = icrf_integrate(_constant_refiner("accel", 2.0), x0, feats, n, m, noise=1.0)
    assert accel.std().item() > 0.5  # v0 = randn passed straight into x
    with pytest.raises(ValueError, match="'accel' or 'exact'"):
        Refiner(4, form="velocity")


def test_flow_keep_leaves_pixels_that_already_agree_with_the_gt():
    """x1 clamped per pixel to [min(x0, -7), max(x0, 4)]: by hand on six pixels."""
    x0 = torch.tensor([-12.0, -3.0, 0.0, 6.0, 2.0, -9.0]).view(1, 1, 1, 6)
    gt = torch.tensor([0.0, 0.0, 0.5, 1.0, 1.0, 0.9]).view(1, 1, 1, 6)
    *_, a = flow_sample(x0, gt, torch.Generator().manual_seed(0), noise=0.0, keep=(-7.0, 4.0))
    # a = x1 - x0 with v0 = 0: background already below -7 stays, one at -3 goes to -7; the
    # half-way pixel goes to logit(0.5) = 0; a core at 6 stays, one at 2 goes to 4; GT 0.9
    # goes to logit(0.9) = 2.197
    expected = torch.tensor([0.0, -4.0, 0.0, 0.0, 2.0, 2.1972 + 9.0])
    assert torch.allclose(a.flatten(), expected, atol=1e-3)


def test_map_kl_by_hand_and_the_gt_its_own_optimum():
    """KL(G || P) of sum-normalised maps: two pixels by hand; zero for any multiple of the GT."""
    gt = torch.tensor([3.0, 1.0]).view(1, 1, 1, 2)  # normalised (0.75, 0.25)
    prob = torch.tensor([0.5, 0.5]).view(1, 1, 1, 2)
    expected = 0.75 * np.log(0.75 / 0.5) + 0.25 * np.log(0.25 / 0.5)
    assert map_kl(gt, prob).item() == pytest.approx(expected, rel=1e-4)
    blob = torch.rand(2, 1, 8, 8)
    assert map_kl(blob, 0.3 * blob).item() == pytest.approx(0.0, abs=1e-5)
    assert map_kl(blob, blob.flip(-1)).item() > 0.01


def test_newton_target_is_one_fisher_step_and_its_mean_is_the_calibrated_map():
    """x1 = x0 + (G - p0) / (p0 (1 - p0)) clamped to +-4: by hand; averaged over GT draws the
    target step is zero exactly where sigmoid(x0) is the GT's mean (BCE's optimum), where the
    logit target's mean lies below it."""
    x0 = torch.tensor([-12.0, -3.0, 0.0, 6.0, 2.0, -9.0]).view(1, 1, 1, 6)
    gt = torch.tensor([0.0, 0.0, 0.5, 1.0, 1.0, 0.9]).view(1, 1, 1, 6)
    gen = torch.Generator().manual_seed(0)
    *_, a = flow_sample(x0, gt, gen, space="newton", noise=0.0, keep=(-7.0, 4.0))
    p = torch.sigmoid(torch.tensor([-3.0, 2.0]))
    by_hand = [0.0, (-p[0] / (p[0] * (1 - p[0]))).item(), 0.0, 0.0,
               ((1 - p[1]) / (p[1] * (1 - p[1]))).item(), 4.0]  # fmt: skip
    assert torch.allclose(a.flatten(), torch.tensor(by_hand), atol=1e-4)
    # a pixel whose GT is 1 in 30 % of the images and 0 otherwise, stage 1 calibrated at 0.3
    x0 = torch.full((10, 1, 1, 1), float(np.log(0.3 / 0.7)))
    gt = torch.tensor([1.0] * 3 + [0.0] * 7).view(10, 1, 1, 1)
    *_, a = flow_sample(x0, gt, gen, space="newton", noise=0.0)
    assert a.mean().item() == pytest.approx(0.0, abs=1e-5)
    *_, a = flow_sample(x0, gt, gen, space="logit", noise=0.0)
    # the logit target's mean: 0.3 x 10 + 0.7 x (-10) = -4, sigmoid 0.018 against 0.3
    assert (x0 + a).mean().item() == pytest.approx(-4.0, abs=1e-4)


def test_stage2_loss_trains_what_its_options_say():
    """Frozen: only the refiner gets gradients; joint: the net too, with its stage-1 loss; the
    output loss reaches the refiner through the unrolled integration even at MSE weight 0."""
    from tracer_bt.perception.train import TrainConfig, build_models, stage2_loss

    gen = torch.Generator().manual_seed(0)
    gt = torch.zeros(2, 1, 16, 16)
    gt[..., 4:9, 5:11] = 1.0
    batch = (torch.randn(2, 3, 16, 16, generator=gen), torch.ones(2, 1, 16, 16),
             torch.tensor([0, 1]), torch.tensor([0, 2]), gt)  # fmt: skip

    def grads(**kw):
        config = TrainConfig(widths=(4, 8), flow_form="exact", **kw)
        net, refiner = build_models(config)
        loss, parts = stage2_loss(net, refiner, batch, config)
        loss.backward()
        norm = [sum(float(q.grad.abs().sum()) for q in m.parameters() if q.grad is not None)
                for m in (net, refiner)]  # fmt: skip
        return parts, norm

    parts, (net_g, ref_g) = grads()
    assert set(parts) == {"mse"} and net_g == 0.0 and ref_g > 0
    parts, (net_g, ref_g) = grads(stage2_joint=True, out_weight=1.0)
    assert set(parts) == {"mse", "sup", "out"} and net_g > 0 and ref_g > 0
    parts, (_, ref_g) = grads(flow_weight=0.0, out_weight=1.0, out_kl=1.0)
    assert set(parts) == {"mse", "out", "out_kl"} and ref_g > 0
    with pytest.raises(ValueError, match="flow_space 'logit'"):
        grads(flow_space="prob", out_weight=1.0)
