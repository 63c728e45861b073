"""Benchmark phase vision: dockbot's wake-sleep code against PCA and FastICA on the same held-out crops.

    python bench/vision.py                          # trains the default preset first (a few minutes)
    python bench/vision.py --run outputs/vision/<run>   # or measures a trained run
    python bench/vision.py --override vision.network.topographic_sigma=1.0   # a variant of the preset

Every method gets the same preprocessed crops: references are fitted on training crops, and all are
measured on the fixed seeded crops of the held-out photos that ``python train.py phase=vision``
evaluates on. PCA with as many components as the sheet has units is the best linear reconstruction (a
bound, not a rival); FastICA's filters are the classic sparse-coding reference. Receptive-field shares
use the definitions of :mod:`dockbot.receptive_fields`. Prints a Markdown table (and JSON lines).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
import warnings
from pathlib import Path

import torch
from hydra import compose, initialize_config_dir

from dockbot.conf import CONFIG_DIR
from dockbot.data.photos import load_photo_sets
from dockbot.phases.options import TrainOptions
from dockbot.phases.vision import eval_crops, evaluate_vision, train_vision
from dockbot.receptive_fields import active_share, field_shares, kurtosis
from dockbot.runtime.vision import VisionConfigs, load_vision_model

ROOT = Path(__file__).resolve().parents[1]


def reference_row(name: str, filters: torch.Tensor, encode, decode, x: torch.Tensor, shape, seconds: float) -> dict:
    """The same measures as :func:`evaluate_vision` for a linear reference method."""
    code = encode(x)
    residual = x - decode(code)
    return {
        "method": name,
        "reconstruction_error": round(float(residual.pow(2).sum() / (x - x.mean(0)).pow(2).sum()), 4),
        "active_share": round(active_share(code, tolerance=1e-6), 4),
        "kurtosis": round(kurtosis(code), 2),
        "fields": field_shares(filters.reshape(len(filters), *shape)).as_dict(),
        "train_seconds": round(seconds, 1),
    }


def main() -> None:
    """Train (or load) the vision run, fit the references, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--run", help="a trained vision run folder or checkpoint (default: train one now)")
    parser.add_argument("--override", action="append", default=[], help="a Hydra override of the preset")
    parser.add_argument("--fit-crops", type=int, default=20000, help="training crops for PCA and ICA")
    args = parser.parse_args()
    if args.run is None:
        with initialize_config_dir(config_dir=str(CONFIG_DIR), version_base="1.3"):
            cfg = compose(config_name="train", overrides=["phase=vision", *args.override])
        run_dir = Path(tempfile.mkdtemp(prefix="bench_vision_"))
        train_vision(TrainOptions.from_config(cfg), run_dir)
        args.run = str(run_dir)
    model = load_vision_model(args.run)
    configs = VisionConfigs.from_config(model.config)
    split = load_photo_sets(configs.data)
    train_set, held_out = split.train, split.test
    crops = eval_crops(held_out, configs.data)
    ours = evaluate_vision(model, crops)
    summary = json.loads((Path(args.run) / "eval.json").read_text()) if Path(args.run).is_dir() else {}
    rows = [{"method": "dockbot wake-sleep (W^bu)", **{k: ours[k] for k in ("reconstruction_error", "active_share",
             "kurtosis", "fields")}, "train_seconds": summary.get("train_seconds"),
             "crops_per_second": summary.get("crops_per_second")}]  # fmt: skip

    from sklearn.decomposition import PCA, FastICA

    units, shape = model.network.units, model.preprocessor.shape
    with torch.no_grad():
        fit = model.preprocessor(train_set.crops(args.fit_crops, torch.Generator().manual_seed(1))).double()
        x = model.preprocessor(crops).double()
    started = time.perf_counter()
    pca = PCA(n_components=units, random_state=0).fit(fit.numpy())
    components, mean = torch.from_numpy(pca.components_), torch.from_numpy(pca.mean_)
    rows.append(reference_row(f"PCA, {units} components", components, lambda v: (v - mean) @ components.T,
                              lambda c: c @ components + mean, x, shape, time.perf_counter() - started))  # fmt: skip
    started = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # FastICA warns when it stops at max_iter; the table shows the result
        ica = FastICA(n_components=units, whiten="unit-variance", max_iter=400, random_state=0).fit(fit.numpy())
    unmixing, mixing = torch.from_numpy(ica.components_), torch.from_numpy(ica.mixing_)
    ica_mean = torch.from_numpy(ica.mean_)
    rows.append(reference_row(f"FastICA, {units} components", unmixing, lambda v: (v - ica_mean) @ unmixing.T,
                              lambda c: c @ mixing.T + ica_mean, x, shape, time.perf_counter() - started))  # fmt: skip

    print(f"held-out photos {held_out.names}, {len(crops)} crops; {units} units; preset overrides {args.override}")
    print("| method | localised | oriented | colour selective | recon. error / variance | active share | kurtosis "
          "| training time (s) | crops/s |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    for row in rows:
        f = row["fields"]
        print(f"| {row['method']} | {f['localised']:.2f} | {f['oriented']:.2f} | {f['colour_selective']:.2f} | "
              f"{row['reconstruction_error']:.3f} | {row['active_share']:.3f} | {row['kurtosis']:.1f} | "
              f"{row['train_seconds']} | {row.get('crops_per_second', '')} |")  # fmt: skip
    for row in rows:
        print(json.dumps(row))


if __name__ == "__main__":
    main()
