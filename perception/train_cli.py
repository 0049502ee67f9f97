"""``tracer-bt train-affordance``: train the affordance model (stage 1, then ICRF stage 2).

Example: ``tracer-bt train-affordance --data data/aff --out runs/scbr --ship`` trains on the
dataset's ``train`` split with the SCBR loss (``--render 400`` renders the dataset first, or
finishes an interrupted render: the shipped model from a clean checkout in one command),
writes ``runs/scbr/last.pt`` (resumable with ``--resume``), ``model.pt`` and ``summary.json``,
and with ``--ship`` copies the model into the package
(``tracer_bt/perception/weights/affordance.pt``) where ``--perception model`` finds it.
"""

from __future__ import annotations

import argparse
import shutil

__all__ = ["EXAMPLES", "HELP", "add_arguments", "main"]

HELP = "train the affordance model (SCBR stage 1, ICRF stage 2) on a rendered dataset"
EXAMPLES = """examples:
  tracer-bt train-affordance --data data/aff --out runs/scbr       SCBR stage 1, then ICRF
  tracer-bt train-affordance --data data/aff --loss bce --stage2-steps 0 --out runs/bce
  tracer-bt train-affordance --data data/aff --out runs/scbr --resume   go on from last.pt
  tracer-bt train-affordance --data data/aff --out runs/j --stage2-joint --out-weight 1
                                                 stage 2 trains the net too, output BCE
  tracer-bt train-affordance --data data/aff --out runs/cf --crossfit 2 --crossfit-mix \
      --refiner-input mask --flow-form exact --flow-keep -7 4 --out-weight 1 --out-kl 1
                                                 ICRF on out-of-fold maps of 2 fold models"""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of the ``train-affordance`` verb."""
    from tracer_bt.perception.train import TrainConfig

    d = TrainConfig()
    parser.add_argument(
        "--data", required=True, nargs="+",
        help="dataset folder(s) (tracer-bt dataset --out); --render renders into the first",
    )  # fmt: skip
    parser.add_argument("--out", default="runs/affordance", help="run folder (runs/affordance)")
    parser.add_argument("--loss", choices=("scbr", "bce"), default="scbr", help="stage-1 loss")
    parser.add_argument("--con-weight", type=float, default=d.con_weight,
                        help="SCBR c_con: lambda_con = c_con / (L_sup + eps)")  # fmt: skip
    parser.add_argument("--grad-weight", type=float, default=d.grad_weight,
                        help="SCBR c_grad: lambda_grad = c_grad / (L_sup + eps)")  # fmt: skip
    parser.add_argument("--kl-form", choices=("pixel", "spatial"), default=d.kl_form,
                        help="SCBR L_con: per-pixel Bernoulli KL or KL over the map")  # fmt: skip
    parser.add_argument("--flow-space", choices=("prob", "logit", "newton"), default=d.flow_space,
                        help="ICRF x0, x1: probabilities, logits, logit + Fisher step")  # fmt: skip
    parser.add_argument("--flow-noise", type=float, default=d.flow_noise,
                        help="ICRF's v0 scale (v0 = noise N(0, 1))")  # fmt: skip
    parser.add_argument("--flow-clamp", type=float, default=d.flow_clamp,
                        help="ICRF's x1 = logit(GT) clamped to +-this")  # fmt: skip
    parser.add_argument(
        "--flow-form", choices=("accel", "exact"), default=d.flow_form,
        help="ICRF refiner output: a_theta, or u_theta (a = (u - v) / (1 - tau))",
    )  # fmt: skip
    parser.add_argument(
        "--flow-keep", nargs=2, type=float, default=d.flow_keep, metavar=("LO", "HI"),
        help="ICRF's x1 = logit(GT) clamped per pixel to [min(x0, LO), max(x0, HI)]",
    )  # fmt: skip
    parser.add_argument("--stage2-joint", action="store_true",
                        help="stage 2 also trains the stage-1 net (its loss kept)")  # fmt: skip
    for flag, key, text in (
        ("--lr2-net", "lr2_net", "the stage-1 net's learning rate in a joint stage 2"),
        ("--flow-weight", "flow_weight", "weight of ICRF's flow MSE in stage 2"),
        ("--out-weight", "out_weight", "weight of BCE(ICRF's N x M output, GT), unrolled"),
        ("--out-kl", "out_kl", "weight of KL(GT || ICRF's output), maps sum-normalised"),
        ("--x0-noise", "x0_noise", "stage 2: x0 plus a smooth random field of this std"),
    ):
        parser.add_argument(flag, type=float, default=getattr(d, key), help=text)
    parser.add_argument("--crossfit", type=int, default=d.crossfit_folds, metavar="K",
                        help="stage 2 on out-of-fold maps of K fold models")  # fmt: skip
    parser.add_argument("--crossfit-steps", type=int, default=d.crossfit_steps,
                        help="stage-1 steps of each --crossfit fold model")  # fmt: skip
    parser.add_argument("--crossfit-mix", action="store_true",
                        help="--crossfit: also the main net's own maps, half each")  # fmt: skip
    parser.add_argument("--refiner-input", choices=("features", "mask"), default=d.refiner_input,
                        help="ICRF conditioning: decoder features, or mask + x0")  # fmt: skip
    parser.add_argument("--out-icrf", nargs=2, type=int, default=d.out_icrf, metavar=("N", "M"),
                        help="N x M of the integrated output the output losses score")  # fmt: skip
    parser.add_argument("--stage1-steps", type=int, default=d.stage1_steps, help="SCBR steps")
    parser.add_argument("--stage2-steps", type=int, default=d.stage2_steps, help="0: no ICRF")
    parser.add_argument("--batch", type=int, default=d.batch, help="samples per step")
    parser.add_argument("--size", type=int, default=d.size, help="network input size [px]")
    parser.add_argument("--seed", type=int, default=d.seed, help="weights and batches")
    parser.add_argument("--threads", type=int, default=d.threads, help="torch threads")
    parser.add_argument("--resume", action="store_true", help="continue from OUT/last.pt")
    parser.add_argument(
        "--render",
        type=int,
        default=0,
        metavar="N",
        help="first render (or finish rendering) N scenes into --data",
    )
    parser.add_argument("--workers", type=int, default=1, help="render processes (--render)")
    parser.add_argument("--ship", action="store_true", help="copy model.pt into the package")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def main(args: argparse.Namespace) -> int:
    """Train; 0 on success, 2 on a bad dataset or arguments."""
    from tracer_bt.perception.provider import SHIPPED
    from tracer_bt.perception.train import TrainConfig, train

    if min(args.stage1_steps, args.batch, args.size) < 1 or args.stage2_steps < 0:
        print("tracer-bt train-affordance: steps, batch and size must be positive")
        return 2
    if args.size % 8:
        print(f"tracer-bt train-affordance: --size must be a multiple of 8, got {args.size}")
        return 2
    config = TrainConfig(
        stage1_steps=args.stage1_steps, stage2_steps=args.stage2_steps, batch=args.batch,
        scbr=args.loss == "scbr", con_weight=args.con_weight, grad_weight=args.grad_weight,
        seed=args.seed, size=args.size, threads=args.threads, kl_form=args.kl_form,
        flow_space=args.flow_space, flow_noise=args.flow_noise, flow_clamp=args.flow_clamp,
        flow_form=args.flow_form, flow_keep=tuple(args.flow_keep) if args.flow_keep else None,
        stage2_joint=args.stage2_joint, lr2_net=args.lr2_net, flow_weight=args.flow_weight,
        out_weight=args.out_weight, out_kl=args.out_kl, x0_noise=args.x0_noise,
        out_icrf=tuple(args.out_icrf), crossfit_folds=args.crossfit,
        crossfit_steps=args.crossfit_steps, refiner_input=args.refiner_input,
        crossfit_mix=args.crossfit_mix,
    )  # fmt: skip
    try:
        if args.render:
            from tracer_bt.perception.dataset import build

            build(args.data[0], args.render, workers=args.workers, quiet=args.quiet)
        summary = train(args.data, args.out, config, resume=args.resume, quiet=args.quiet)
    except (FileNotFoundError, ValueError) as e:
        print(f"tracer-bt train-affordance: {e}")
        return 2
    print(
        f"trained on {summary['samples']} samples ({summary['frames']} frames): "
        f"stage 1 {summary['seconds']['stage1']} s, stage 2 {summary['seconds']['stage2']} s; "
        f"model {args.out}/model.pt"
    )
    if args.ship:
        SHIPPED.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(f"{args.out}/model.pt", SHIPPED)
        print(f"shipped: {SHIPPED}")
    return 0
