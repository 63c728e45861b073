"""``train.py``'s options, typed and range-checked once at the door (``conf/train.yaml``, ``conf/phase/``).

:meth:`TrainOptions.from_config` turns the composed config into a frozen dataclass: the run's own keys
and the selected phase's settings (:class:`VisionPhase`, :class:`WherePhase`, :class:`RlPhase`, or the
main job's :class:`JobPhase`). The presets' sections (``vision``, ``where``, ``rl``, ``world``) travel as
the resolved config, plain, which each phase types with its own classes
(:class:`~dockbot.runtime.vision.VisionConfigs`, ...) and a checkpoint carries whole. A default given
here is only for configs written before its key existed (a checkpoint being resumed); ``conf/`` holds the
defaults of a new run.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, TypeVar

from omegaconf import OmegaConf

from dockbot.config import build_section
from dockbot.errors import DockbotError
from dockbot.robots.options import DeployOptions, at_least, deploy_defaults

T = TypeVar("T")


def _plain(values: Any, section: str) -> dict[str, Any]:
    """A config node as a plain dict (resolved), or one error naming ``section``."""
    if OmegaConf.is_config(values):
        values = OmegaConf.to_container(values, resolve=True)
    if not isinstance(values, Mapping):
        raise DockbotError(f"{section} must be a mapping of keys to values, got {values!r}")
    return dict(values)


@dataclass(frozen=True)
class StepPhase:
    """What a phase counted in steps has: its name and the intervals of its logs, figures and checkpoints."""

    name: str
    log_every_steps: int
    figure_every_steps: int
    checkpoint_every_steps: int

    MINIMUMS: ClassVar[dict[str, int]] = {}  # a phase's other whole numbers and their least values

    @classmethod
    def from_mapping(cls, values: Any, section: str = "phase") -> Any:
        """Build from ``phase``, checking every value."""
        phase = build_section(cls, values, section)
        at_least(phase, f"{section}.", log_every_steps=1, figure_every_steps=1, checkpoint_every_steps=1,
                 **cls.MINIMUMS)  # fmt: skip
        return phase


@dataclass(frozen=True)
class VisionPhase(StepPhase):
    """``phase=vision`` (``conf/phase/vision.yaml``)."""

    sleep_beside: bool = True
    resume_command: str | None = None  # a main job's phase: what Ctrl-C says (continue the whole job)


@dataclass(frozen=True)
class WherePhase(StepPhase):
    """``phase=where`` (``conf/phase/where.yaml``)."""

    scene_worker: bool = True
    hierarchy_threads: int | None = None  # torch threads while a deep eye's hierarchy learns (None: the run's)
    resume_command: str | None = None

    MINIMUMS: ClassVar[dict[str, int]] = {"hierarchy_threads": 1}


@dataclass(frozen=True)
class EvalSettings:
    """``phase.eval`` of phase rl: the greedy evaluation at the end."""

    episodes: int
    seed: int
    top_views: int

    @classmethod
    def from_mapping(cls, values: Any, section: str = "phase.eval") -> EvalSettings:
        """Build from ``phase.eval``, checking every value."""
        settings = build_section(cls, values, section)
        at_least(settings, f"{section}.", episodes=1, seed=0, top_views=0)
        return settings


@dataclass(frozen=True)
class RlPhase:
    """``phase=rl`` (``conf/phase/rl.yaml``)."""

    name: str
    log_every_env_steps: int
    figure_every_env_steps: int
    checkpoint_every_env_steps: int
    eval: EvalSettings
    collapse_env_steps: int | None = None  # no trial docked in this many env steps in a row: collapsed, it stops
    resume_command: str | None = None

    @classmethod
    def from_mapping(cls, values: Any, section: str = "phase") -> RlPhase:
        """Build from ``phase``, checking every value."""
        data = _plain(values, section)
        evaluation = EvalSettings.from_mapping(data.get("eval") or {}, f"{section}.eval")
        phase = build_section(cls, data, section, eval=evaluation)
        at_least(phase, f"{section}.", log_every_env_steps=1, figure_every_env_steps=1, checkpoint_every_env_steps=1,
                 collapse_env_steps=1)  # fmt: skip
        return phase


LOOP_KEYS = ("episodes", "seed", "videos", "texture_contrasts", "parallel", "distractors", "distractor_contrasts")


@dataclass(frozen=True)
class LoopSettings:
    """``phase.loop`` of the main job: its unseen scenes, and ``deploy.py``'s options for each (``scene``)."""

    episodes: int
    seed: int
    videos: int  # movies of the first scene's first episodes
    texture_contrasts: tuple[float, ...]
    parallel: bool
    distractors: int
    distractor_contrasts: tuple[float, ...]
    scene: DeployOptions  # the other keys over conf/deploy.yaml's defaults; each scene sets its photos and counts

    @classmethod
    def from_mapping(cls, values: Any, section: str = "phase.loop") -> LoopSettings:
        """Build from ``phase.loop``, checking every value (the deploy keys as ``deploy.py`` checks them)."""
        data = _plain(values, section)
        defaults = deploy_defaults()
        deploy = {key: value for key, value in data.items() if key not in LOOP_KEYS}
        deploy["camera"] = {**defaults["camera"], **(deploy.get("camera") or {})}
        scene = DeployOptions.from_config({**defaults, **deploy, "perception": "vision", "starts": None,
                                           "greedy": True})  # fmt: skip
        loop = build_section(cls, {key: data[key] for key in LOOP_KEYS if key in data}, section, scene=scene)
        at_least(loop, f"{section}.", episodes=1, seed=0, videos=0, distractors=0)
        if not loop.texture_contrasts:
            raise DockbotError(f"{section}.texture_contrasts names no contrast; the loop needs at least one scene")
        return loop


@dataclass(frozen=True)
class JobPhase:
    """``phase=all``, the main job (``conf/phase/all.yaml``): each phase's settings, rl beside, the loop."""

    name: str
    rl_beside: bool
    vision: VisionPhase
    where: WherePhase
    rl: RlPhase
    loop: LoopSettings

    @classmethod
    def from_mapping(cls, values: Any, section: str = "phase") -> JobPhase:
        """Build from ``phase``, checking every value."""
        data = _plain(values, section)
        parts = {name: kind.from_mapping(data.get(name) or {}, f"{section}.{name}")
                 for name, kind in (("vision", VisionPhase), ("where", WherePhase), ("rl", RlPhase))}  # fmt: skip
        loop = LoopSettings.from_mapping(data.get("loop") or {}, f"{section}.loop")
        return build_section(cls, data, section, **parts, loop=loop)


PHASES: dict[str, type] = {"vision": VisionPhase, "where": WherePhase, "rl": RlPhase, "all": JobPhase}


@dataclass(frozen=True)
class TrainOptions:
    """Everything ``train.py`` reads at its top level, the phase's settings, and the resolved config it came from."""

    config: dict[str, Any]  # the resolved config, plain: what the run folder records and a checkpoint carries
    phase: VisionPhase | WherePhase | RlPhase | JobPhase
    seed: int
    torch_threads: int | None = None
    matmul_precision: str = "auto"
    resume: str | None = None
    vision_checkpoint: str | None = None  # phase where: the vision run it starts from (None: the newest)
    runs_root: str = "outputs"

    @classmethod
    def from_config(cls, cfg: Any) -> TrainOptions:
        """Build from a composed (or a checkpoint's) train config, checking every value."""
        values = _plain(cfg, "the config")
        phase = values.get("phase")
        name = phase.get("name") if isinstance(phase, Mapping) else phase
        if name not in PHASES:
            raise DockbotError(f"phase {name!r} is not available; choose phase=all, vision, where or rl")
        top = {key: values[key] for key in ("seed", "torch_threads", "matmul_precision", "resume", "vision_checkpoint",
                                            "runs_root") if key in values}  # fmt: skip
        options = build_section(cls, top, "", config=values, phase=PHASES[name].from_mapping(phase))
        at_least(options, "", seed=0, torch_threads=1)
        return options

    def settings(self, kind: type[T]) -> T:
        """The phase's settings, which must be of ``kind`` (a phase trained with another phase's is one error)."""
        if not isinstance(self.phase, kind):
            raise DockbotError(f"these are the options of phase {self.phase.name}, not of {kind.__name__}")
        return self.phase

    def with_config(self, **changes: Any) -> TrainOptions:
        """The same options with top-level keys of the config changed (each a whole section or value)."""
        return TrainOptions.from_config({**self.config, **changes})

    def for_phase(self, name: str, **changes: Any) -> TrainOptions:
        """A main job's options for its phase ``name``: the job's config with ``phase`` set to that phase's."""
        if name not in self.config["phase"]:
            raise DockbotError(f"phase=all has no settings for phase {name!r} (conf/phase/all.yaml)")
        return self.with_config(**{"resume": None, **changes, "phase": self.config["phase"][name]})

    def with_resume_command(self, command: str) -> TrainOptions:
        """The same options, with the phase telling Ctrl-C to give ``command`` (a main job's: continue the job)."""
        return self.with_config(phase={**self.config["phase"], "resume_command": command})
