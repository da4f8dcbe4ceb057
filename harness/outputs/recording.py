"""Headless Rerun recordings (``.rrd``) of one run, and a reader for them.

A run is written with a dedicated ``rr.RecordingStream`` saved straight to a file (no
viewer is ever spawned), one ``send_columns`` call per entity on the ``sim_time``
duration timeline; the signals of one plot share an entity (several scalar series,
named by a static ``SeriesLines``: Rerun's cost is per entity, not per series), and
the default layout of ``harness.outputs.blueprint`` stored in the file.
Entity paths, units and the layout are documented in ``docs/recording.md``.
"""

from __future__ import annotations

import uuid
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr
from rerun.chunk import RrdReader

from harness.core.atomic import atomic_write, partial_name, write_error
from harness.core.errors import UserError
from harness.core.simulation import Record
from harness.outputs.blueprint import LAYOUTS, default_blueprint
from harness.plants.registry import DEFAULT_PLANT, Channel, plant_kind
from harness.scoring.rover import FLAG_NAMES, summarize

TIMELINE = "sim_time"
_RAD_TO_DEG = 180.0 / np.pi
_M_TO_UM = 1e6


ROVER_FLAGS = (*FLAG_NAMES, "pio")
_SKIPPED = {"time_s", "t_s"}
# Distinct colours, PIO drawn thick, since the five 0/1 lines share one plot.
_FLAG_STYLE = {
    "q_amp": ([86, 180, 233], 1.5),
    "freq": ([230, 159, 0], 1.5),
    "cmd_amp": ([0, 158, 115], 1.5),
    "phase": ([204, 121, 167], 1.5),
    "pio": ([213, 94, 0], 3.5),
}


def channel(signal: str, channels: Mapping[str, Channel]) -> Channel:
    """The entity a bus signal is logged to (the plant's ``channels``); signals the plant
    does not declare go under ``signals/``."""
    if signal in channels:
        return channels[signal]
    return Channel(f"signals/{signal}", 1.0, "bus")


def _panels(
    bus: Mapping[str, np.ndarray], channels: Mapping[str, Channel]
) -> dict[str, list[tuple[str, str, float]]]:
    """Signals packed by entity: the channel path's parent is the entity (one per plot),
    its last part the series name; ``(signal, series name, scale)`` in bus order.

    A second signal on a taken path goes to ``signals/<signal>`` as the bus has it.
    """
    panels: dict[str, list[tuple[str, str, float]]] = {}
    used: set[str] = set()
    for signal in bus:
        ch = channel(signal, channels)
        if ch.path in used:
            ch = Channel(f"signals/{signal}", 1.0, "bus")
        used.add(ch.path)
        entity, _, name = ch.path.rpartition("/")
        panels.setdefault(entity or "signals", []).append((signal, name, ch.scale))
    return panels


def write_recording(
    path: str | Path,
    record: Record,
    member: int = 0,
    *,
    rover_flags: np.ndarray | None,
    params: dict[str, Any],
    status: str,
    reason: str | None,
    plant: str = DEFAULT_PLANT,
    stride_ticks: int = 1,
    later: Callable[[Callable[[], Any]], None] | None = None,
) -> Path:
    """Write one run to an ``.rrd`` file, headless, with the default layout stored in it.

    Parameters
    ----------
    path : str or Path
        Output file (parents are created).
    record : Record
        The run; only the ``record.n_valid[member]`` valid ticks are logged.
    member : int
        Which member of the batch to record.
    rover_flags : ndarray of bool, shape (n_ticks, 5), optional
        ROVER flags q_amp, freq, cmd_amp, phase, PIO per tick (ticks past the end of the
        run are ignored).
    params : dict
        The run's parameters, stored as static text at ``run/params``.
    status, reason : str
        Outcome of the run, stored at ``run/status``.
    plant : str
        The run's plant kind: its declared channels name the entities, and its layout
        (``aircraft`` or ``piezo``) chooses the derived entities (3D attitude or
        displacement error) and the viewer layout.
    stride_ticks : int
        Log every ``stride_ticks``-th tick (1: all) plus always the last valid one. The
        cost of a recording is proportional to the ticks logged; PIO events always come
        from every tick.
    later : callable, optional
        Where the file is finished (``harness.execution.later.Later``): everything is
        sent here, then ``later`` is given the steps that only wait (Rerun writing what
        was sent, ``fsync``, the rename to ``path``); the file is complete once they have
        run. Without it the file is complete on return.

    Returns
    -------
    Path
        The file written.
    """
    declared = plant_kind(plant)
    layout, channels = declared.layout, declared.channels
    if layout not in LAYOUTS:
        raise UserError(f"recording layout {layout!r} is unknown; allowed: {', '.join(LAYOUTS)}")
    n_members = record.data.shape[2]
    if not 0 <= member < n_members:
        raise UserError(f"member {member} is out of range; the record has {n_members}")
    if not (isinstance(stride_ticks, int) and stride_ticks >= 1):
        raise UserError(f"stride_ticks must be a whole number >= 1, got {stride_ticks!r}")
    n = int(record.n_valid[member])
    flags = _checked_flags(rover_flags, n)
    path = Path(path)

    ticks = np.arange(0, n, stride_ticks)
    if n and ticks[-1] != n - 1:
        ticks = np.append(ticks, n - 1)  # a run always ends on its last valid tick
    time_s = ticks * record.dt_s
    values = record.data[ticks, :, member]
    bus = {s: values[:, i] for i, s in enumerate(record.signals) if s not in _SKIPPED}

    panels = _panels(bus, channels)
    blueprint = default_blueprint(layout, {p.split("/")[0] for p in panels})

    def send(tmp: Path) -> rr.RecordingStream:
        rec = rr.RecordingStream(
            f"pio_harness_{layout}", recording_id=uuid.uuid4(), send_properties=False
        )
        rec.save(tmp, default_blueprint=blueprint)
        try:
            times = [rr.TimeColumn(TIMELINE, duration=time_s)]
            for entity, series in panels.items():
                columns = np.stack([bus[s] * scale for s, _, scale in series], axis=1)
                _send_scalars(rec, entity, times, columns)
                names = [name for _, name, _ in series]
                rec.log(entity, rr.SeriesLines(names=names), static=True, strict=True)
            if flags is not None:
                _send_scalars(rec, "rover", times, flags[ticks].astype(np.float64))
                colors, widths = zip(*(_FLAG_STYLE[name] for name in ROVER_FLAGS), strict=True)
                style = rr.SeriesLines(colors=colors, widths=widths, names=ROVER_FLAGS)
                rec.log("rover", style, static=True, strict=True)
            if layout == "aircraft" and "theta_rad" in bus:
                _send_attitude(rec, times, bus["theta_rad"], bus.get("h_m"))
            if layout == "piezo" and {"y_ref_m", "y_m"} <= bus.keys():
                error_um = (bus["y_ref_m"] - bus["y_m"]) * _M_TO_UM
                _send_scalars(rec, "piezo/error", times, error_um)
            end_s = float(time_s[-1]) if n else 0.0
            _send_events(rec, record, flags, status, reason, end_s)
            rec.log("run/params", rr.TextDocument(_params_text(params)), static=True, strict=True)
            rec.log(
                "run/status",
                rr.TextDocument(_status_text(status, reason, record, n)),
                static=True,
                strict=True,
            )
        except BaseException:
            _close(rec)
            raise
        return rec

    if later is None:  # a killed writer never leaves a partial .rrd under ``path``
        atomic_write(path, lambda tmp: _close(_sent(send, tmp)))
        return path
    # The same atomic write in two parts: sent now, closed, synced and renamed later.
    rec = _begun(path, send)
    later(lambda: atomic_write(path, lambda _: _close(rec)))
    return path


def _sent(send: Callable[[Path], rr.RecordingStream], tmp: Path) -> rr.RecordingStream:
    try:
        return send(tmp)
    except RuntimeError as exc:  # Rerun's file sink failing (a full disk): an OSError
        raise OSError(str(exc)) from None


def _close(rec: rr.RecordingStream) -> None:
    """Every message on disk (Rerun writes from its own threads), then the file closed."""
    try:
        rec.flush()
        rec.disconnect()
    except RuntimeError as exc:
        raise OSError(str(exc)) from None


def _begun(path: Path, send: Callable[[Path], rr.RecordingStream]) -> rr.RecordingStream:
    """``send`` into the temporary file ``atomic_write`` would write ``path`` under, left
    open for ``atomic_write(path, close)`` to finish; on failure no file is left and the
    error is ``atomic_write``'s one-line ``UserError`` (``write_error``)."""
    tmp = partial_name(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return _sent(send, tmp)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise write_error(path, exc) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _checked_flags(rover_flags: np.ndarray | None, n: int) -> np.ndarray | None:
    if rover_flags is None:
        return None
    flags = np.asarray(rover_flags)
    if flags.ndim != 2 or flags.shape[1] != len(ROVER_FLAGS) or flags.shape[0] < n:
        raise UserError(
            f"rover_flags must have shape (n_ticks >= {n}, {len(ROVER_FLAGS)}) "
            f"(flags {', '.join(ROVER_FLAGS)}); got {flags.shape}"
        )
    return flags[:n].astype(bool)


def _send_scalars(
    rec: rr.RecordingStream, path: str, times: list[rr.TimeColumn], values: np.ndarray
) -> None:
    rec.send_columns(path, indexes=times, columns=rr.Scalars.columns(scalars=values), strict=True)


def _send_attitude(
    rec: rr.RecordingStream,
    times: list[rr.TimeColumn],
    theta_rad: np.ndarray,
    h_m: np.ndarray | None,
) -> None:
    """A 747-sized box model pitched by θ, raised by the altitude change from the start."""
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True, strict=True)
    rec.log(
        "world/aircraft",
        rr.Boxes3D(
            centers=[[0, 0, 0], [2, 0, 0], [-30, 0, 5], [-30, 0, 1]],
            half_sizes=np.array([[35, 3, 3], [6, 30, 0.5], [3, 0.4, 6], [3, 10, 0.3]], float),
            colors=[[200, 200, 210], [120, 160, 220], [220, 120, 120], [220, 120, 120]],
        ),
        static=True,
        strict=True,
    )
    n = theta_rad.shape[0]
    translation = np.zeros((n, 3))
    if h_m is not None and n:
        translation[:, 2] = h_m - h_m[0]
    # Nose up is a rotation of body +x towards world +z: about -y in a z-up frame.
    half = 0.5 * theta_rad
    quaternion = np.zeros((n, 4))
    quaternion[:, 1] = -np.sin(half)
    quaternion[:, 3] = np.cos(half)
    rec.send_columns(
        "world/aircraft",
        indexes=times,
        columns=rr.Transform3D.columns(translation=translation, quaternion=quaternion),
        strict=True,
    )


def _send_events(
    rec: rr.RecordingStream,
    record: Record,
    flags: np.ndarray | None,
    status: str,
    reason: str | None,
    end_s: float,
) -> None:
    """PIO intervals (as the results table has them) and the end of a failed run."""
    at: list[float] = []
    text: list[str] = []
    level: list[str] = []
    if flags is not None and flags.shape[0]:
        time_s = np.arange(flags.shape[0]) * record.dt_s
        for start, stop in summarize(time_s, flags).intervals:
            at.append(start)
            text.append(f"PIO from {start:.3f} s to {stop:.3f} s ({stop - start:.3f} s)")
            level.append("WARN")
    if record.failure is not None or status != "ok":
        t = record.failure_time_s if record.failure_time_s is not None else end_s
        at.append(float(t))
        text.append(f"run ended at {t:.3f} s ({status}): {record.failure or reason or '-'}")
        level.append("ERROR")
    if at:
        rec.send_columns(
            "events",
            indexes=[rr.TimeColumn(TIMELINE, duration=at)],
            columns=rr.TextLog.columns(text=text, level=level),
            strict=True,
        )


def _params_text(params: dict[str, Any]) -> str:
    return "\n".join(f"{key}: {value}" for key, value in params.items()) or "(no parameters)"


def _status_text(status: str, reason: str | None, record: Record, n: int) -> str:
    lines = [f"status: {status}", f"reason: {reason or '-'}"]
    if record.failure is not None:
        lines.append(f"failure: {record.failure} at {record.failure_time_s} s")
    lines.append(f"ticks: {n} valid of {record.data.shape[0]} at dt {record.dt_s} s")
    return "\n".join(lines)


@dataclass
class RecordingData:
    """What a ``.rrd`` file holds, by entity path (no leading ``/``).

    ``scalars`` and ``time_s`` are the logged values (logged units) and their
    ``sim_time``, one entry per series: ``<entity>/<series name>`` for the series of a
    packed entity (``pitch/theta`` is series ``theta`` of entity ``pitch``; ``series``
    lists each entity's names), ``<entity>`` for an unnamed one; ``text`` holds text
    logs and documents; ``transforms`` the
    ``translation`` (n, 3) and ``quaternion`` (n, 4) columns of 3D transforms.
    """

    scalars: dict[str, np.ndarray] = field(default_factory=dict)
    series: dict[str, list[str]] = field(default_factory=dict)  # entity -> series names
    time_s: dict[str, np.ndarray] = field(default_factory=dict)
    text: dict[str, list[str]] = field(default_factory=dict)
    transforms: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    entities: set[str] = field(default_factory=set)
    application_id: str = ""
    n_blueprints: int = 0
    view_names: list[str] = field(default_factory=list)  # of the stored default layout


def read_recording(path: str | Path) -> RecordingData:
    """Read back a recording written by ``write_recording`` (values in logged units)."""
    path = Path(path)
    if not path.is_file():
        raise UserError(f"recording {path} does not exist")
    reader = RrdReader(path)
    recordings = reader.recordings()
    if not recordings:
        raise UserError(f"{path} holds no recording (is it an .rrd file written by harness?)")
    parts: dict[tuple[str, str], list[tuple[np.ndarray | None, Any]]] = {}
    for chunk in store_chunks(reader, recordings[0]):
        batch = chunk.to_record_batch()
        entity = chunk.entity_path.lstrip("/")
        names = batch.schema.names
        t = None
        if TIMELINE in names:
            ns = batch.column(names.index(TIMELINE)).cast(pa.int64()).to_numpy()
            t = ns * 1e-9
        for name in names:
            if ":" in name:
                parts.setdefault((entity, name), []).append((t, batch.column(names.index(name))))
    out = RecordingData(application_id=recordings[0].application_id)
    blueprints = reader.blueprints()
    out.n_blueprints = len(blueprints)
    for store in blueprints:
        for chunk in store_chunks(reader, store):
            batch = chunk.to_record_batch()
            if "ViewBlueprint:display_name" in batch.schema.names:
                names = batch.column(batch.schema.names.index("ViewBlueprint:display_name"))
                out.view_names.extend(names.flatten().to_pylist())
    for (entity, component), pieces in parts.items():
        out.entities.add(entity)
        t = _concat_time([p[0] for p in pieces])
        columns = [p[1] for p in pieces]
        order = np.argsort(t, kind="stable") if t is not None else None
        if component == "Scalars:scalars" and t is not None:
            values = _flat_numbers(columns).reshape(len(t), -1)[order]
            names = _series_names(parts.get((entity, "SeriesLines:names")))
            if names is None or len(names) != values.shape[1]:
                names = [None] if values.shape[1] == 1 else [str(i) for i in range(values.shape[1])]
            for i, name in enumerate(names):
                key = entity if name is None else f"{entity}/{name}"
                out.scalars[key] = values[:, i]
                out.time_s[key] = t[order]
            out.series[entity] = [n for n in names if n is not None]
        elif component.endswith(":text"):
            texts = [s for c in columns for s in c.flatten().to_pylist()]
            out.text[entity] = [texts[i] for i in order] if order is not None else texts
        elif component in ("Transform3D:translation", "Transform3D:quaternion"):
            key = component.split(":")[1]
            width = 3 if key == "translation" else 4
            values = _flat_numbers(columns).reshape(-1, width)
            out.transforms.setdefault(entity, {})[key] = (
                values[order] if order is not None else values
            )
    return out


def _series_names(pieces: list[tuple[np.ndarray | None, Any]] | None) -> list[str | None] | None:
    """The series names of a packed entity (its static ``SeriesLines`` names)."""
    if not pieces:
        return None
    return list(pieces[-1][1].flatten().to_pylist())


def store_chunks(reader: RrdReader, store: Any) -> list[Any]:
    """All chunks of one store (recording or blueprint) of an ``.rrd`` file."""
    return reader.stream(store=store).to_chunks()


def _concat_time(times: list[np.ndarray | None]) -> np.ndarray | None:
    present = [t for t in times if t is not None]
    if len(present) < len(times):
        return None
    return np.concatenate(present)


def _flat_numbers(columns: list[pa.Array]) -> np.ndarray:
    """Values of list columns holding one item per row, flattened to numbers."""
    flat = [c.flatten() for c in columns]
    while pa.types.is_fixed_size_list(flat[0].type):
        flat = [c.flatten() for c in flat]
    return np.concatenate([c.to_numpy(zero_copy_only=False) for c in flat])
