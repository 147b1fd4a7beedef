"""geardyn from Python: the models, solvers and studies of the geardyn CLI, with numpy arrays.

Every function here runs the same library code as the CLI command of the same name, so results
equal the CLI's CSV and JSON output to the last bit; bad input raises :class:`InputError` (a
``ValueError``) and a solver failure :class:`SolverError` (a ``RuntimeError``), each carrying the
CLI's one-line message. Solves release the GIL: Python threads run them in parallel.

Units are SI throughout and every column and key names its unit (``_s``, ``_rad_s``, ``_N``,
``_Nm``, ``_hz``)::

    import geardyn
    m = geardyn.Model.bundled("paper2022")
    m.set("mesh.main.damping_ratio", 0.1)
    r = m.simulate(solver="cvode", t_end=0.5)
    r["mesh_force_main_N"]          # numpy array, N
    r.summary["meshes"][0]["segments"][0]["max"]
"""
from __future__ import annotations

import csv
import io
import os
import tempfile
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _core
from ._core import InputError, SolverError

InputError.__module__ = SolverError.__module__ = "geardyn"
__version__: str = _core.__version__
__all__ = ["Model", "Columns", "Response", "Modes", "Frf", "Orbit", "Table", "Sweep", "Study", "InputError", "SolverError", "data_dir", "tune_heap", "merge", "__version__"]

Value = Union[str, float, int, bool]


def _value_text(v: Value) -> str:
    """A value as --set and --param write it (repr of a float is its shortest round-trip form)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    return v if isinstance(v, str) else repr(v)


def data_dir() -> str:
    """The folder of the bundled models: ``$GEARDYN_DATA_DIR`` if set; in the build tree, the source
    tree's data/; installed, the prefix's share/geardyn (found relative to this package)."""
    env = os.environ.get("GEARDYN_DATA_DIR")
    if env:
        return env
    here = os.path.dirname(os.path.realpath(__file__))
    if not here.startswith(os.path.realpath(_core.BUILD_TREE) + os.sep):
        installed = os.path.normpath(os.path.join(here, _core.PACKAGE_TO_DATA))
        if os.path.isdir(installed):
            return installed
    return _core.data_dir()


def tune_heap() -> bool:
    """Tunes glibc's malloc for solves on several threads at once, for the whole process; call it once,
    before starting threads (the CLI does at start-up). Each solve allocates blocks of ~10 MB that
    glibc maps and unmaps per block, and page faults of threads serialise in the kernel: two threads
    then run hardly faster than one after the other. This keeps such blocks in the heap for reuse
    (M_MMAP_THRESHOLD 512 MiB, M_TRIM_THRESHOLD 1 GiB), so freed memory returns to the system
    later. Returns True when applied (glibc)."""
    return _core.tune_heap()


def merge(shards: Sequence[Union[str, os.PathLike]]) -> Table:
    """Reassembles the shard CSVs of ``Model.sweep(shard="I/N")`` / ``geardyn sweep --shard`` (or
    their journals, once finished) into the whole sweep's CSV: ``geardyn merge``. Raises InputError
    on missing, duplicate or mismatched shards. ``.to_csv(path)`` writes it."""
    return Table(_core.merge([os.fspath(p) for p in shards]))


class Columns:
    """Samples in the columns of ``geardyn simulate --out``: ``c[name]`` is a column as a 1-D numpy
    array (``c["t_s"]``, ``c["mesh_force_main_N"]``, ``c["omega_motor_rad_s"]``); ``c.columns`` lists
    the names in CSV order, each ending in its unit; ``c.table`` is the whole CSV as one
    (samples x columns) read-only array; ``c.report`` the command's ``--json`` object."""

    def __init__(self, core: Any, report: Optional[Dict[str, Any]] = None) -> None:
        self._core = core
        self.columns: List[str] = list(core.columns)
        self.table: np.ndarray = core.table
        self.table.flags.writeable = False
        self._index = {name: k for k, name in enumerate(self.columns)}
        self.report: Dict[str, Any] = core.report if report is None else report

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.table[:, self._index[name]]
        except KeyError:
            raise KeyError(f"no column {name!r} (columns: {', '.join(self.columns)})") from None

    def __contains__(self, name: object) -> bool:
        return name in self._index

    def __len__(self) -> int:
        return self.table.shape[0]

    @property
    def t(self) -> np.ndarray:
        """Output times, s."""
        return self["t_s"]

    def to_csv(self, path: Union[str, os.PathLike]) -> None:
        """Writes the CSV, byte for byte what the command's ``--out`` writes (atomically)."""
        self._core.write_csv(os.fspath(path))


class Response(Columns):
    """A time response of :meth:`Model.simulate` (a :class:`Columns`), with ``report``, the object
    ``geardyn simulate --json`` prints without its output-file keys, and its parts below."""

    def __init__(self, core: Any) -> None:
        super().__init__(core)
        self._events: Optional[List[Dict[str, Any]]] = None

    def __repr__(self) -> str:
        return f"<geardyn.Response {self.solver}: {len(self)} samples x {len(self.columns)} columns>"

    @property
    def solver(self) -> str:
        """The solver that ran: cvode, exact, modal or arkode."""
        return self.report["solver"]

    @property
    def summary(self) -> Dict[str, Any]:
        """Per load segment max/min/mean/RMS of every mesh force and shaft torque, dynamic factors and
        contact statistics: the ``summary`` of ``geardyn simulate --json``."""
        return self.report["summary"]

    @property
    def statistics(self) -> Dict[str, Any]:
        """Integrator statistics (steps, RHS evaluations, events, ...): ``statistics`` of the JSON."""
        return self.report["statistics"]

    @property
    def solve_seconds(self) -> float:
        """Wall time of the solve, s (excluding I/O)."""
        return self.report["solve_seconds"]

    @property
    def events(self) -> List[Dict[str, Any]]:
        """Contact events of non-linear meshes in time order, one dict per row of
        ``geardyn simulate --events``: t_s, element, from, to, x_m, xdot_m_s, graze (and
        from_state, to_state for a rectangular mesh stiffness). Empty for a linear model."""
        if self._events is None:
            self._events = self._core.events
        return self._events

    def events_to_csv(self, path: Union[str, os.PathLike]) -> None:
        """Writes the event log CSV of ``geardyn simulate --events`` (atomically)."""
        self._core.write_events_csv(os.fspath(path))


class Modes:
    """Modal analysis of :meth:`Model.modes` (``geardyn modes``), as numpy arrays; modes in columns,
    in ascending frequency, rigid-body modes first.

    dofs: the rotor angles (rad) in state order. frequency_hz, omega_rad_s: natural frequencies
    (0 for rigid modes). rigid: bool per mode. damping_ratio: classical modal damping ratios
    (NaN for rigid modes). shapes: unit-norm mode shapes (largest component positive);
    shapes_mass_normalized: Phi with Phi^T M Phi = I (1/sqrt(kg m^2)). modal_damping: Phi^T C Phi
    (1/s). coupling: |c_ij|/sqrt(c_ii c_jj) of it (NaN where undefined); non_proportionality_index:
    its largest off-diagonal entry (0: classical damping is exact). strain_energy_share: elements x
    modes (element_names). M (kg m^2), C (N m s/rad), K (N m/rad): the assembled matrices.
    report: the object ``geardyn modes --json`` prints.
    """

    def __init__(self, d: Dict[str, Any]) -> None:
        self.report: Dict[str, Any] = d.pop("report")
        self.rigid: np.ndarray = np.array(d.pop("rigid"), dtype=bool)
        for k, v in d.items():
            setattr(self, k, v)

    def __repr__(self) -> str:
        f = ", ".join(f"{x:.6g}" for x in self.frequency_hz)
        return f"<geardyn.Modes {len(self.dofs)} DOF: {f} Hz>"


class Frf:
    """Frequency response of :meth:`Model.frf` (``geardyn frf``): per unit torque at one rotor, the
    mesh forces (N per N m) and shaft torques (N m per N m).

    frequency_hz: the grid. outputs, units: the responses' names and units. direct: complex
    (frequencies x outputs), the solve with the full damping matrix; modal: the same with classical
    modal damping (diagonal of Phi^T C Phi): where they differ the classical assumption is wrong.
    table: the CSV ``geardyn frf`` writes (|H| and phase in degrees per output and method), a
    :class:`Table`. report: the ``--json`` object (with the resonance peaks on the grid).
    """

    def __init__(self, d: Dict[str, Any]) -> None:
        self.report: Dict[str, Any] = d["report"]
        self.frequency_hz: np.ndarray = d["frequency_hz"]
        self.outputs: List[str] = d["outputs"]
        self.units: List[str] = d["units"]
        self.direct: np.ndarray = d["direct"]
        self.modal: np.ndarray = d["modal"]
        self.table: Table = Table(d["csv"])

    def __repr__(self) -> str:
        return f"<geardyn.Frf {len(self.frequency_hz)} frequencies x {len(self.outputs)} outputs>"


class Orbit(Columns):
    """A periodic orbit of :meth:`Model.periodic` (``geardyn periodic``): its samples over one orbit
    period in the simulate columns (a :class:`Columns`), and ``report``, the ``--json`` object:
    period, Floquet multipliers and stability, impact regime per mesh, extents of the outputs."""

    def __repr__(self) -> str:
        return f"<geardyn.Orbit {len(self)} samples, period {self.report.get('period_s')} s>"


class Table:
    """A CSV that a geardyn command writes, parsed: ``columns`` (the header, units in the names),
    ``rows`` (one dict per row: numbers as float, empty cells as NaN, integer columns such as
    ``point`` as int, text as str), ``array()`` (a numpy structured array), ``t[column]`` (one
    column as a numpy array) and ``csv`` (the text itself, byte for byte the command's file)."""

    _INT = ("point", "branch", "period_multiple", "index")
    _STR = ("status", "message")

    def __init__(self, text: str) -> None:
        self.csv: str = text
        lines = [line for line in text.splitlines() if not line.startswith("#")]
        table = list(csv.reader(io.StringIO("\n".join(lines)))) if lines else [[]]
        self.columns: List[str] = table[0]
        body = table[1:]
        kinds = [self._kind(name, [r[k] for r in body]) for k, name in enumerate(self.columns)]
        self._kinds = kinds
        self.rows: List[Dict[str, Any]] = [
            {name: self._convert(kind, v) for name, kind, v in zip(self.columns, kinds, r)} for r in body]

    @classmethod
    def _kind(cls, name: str, values: List[str]) -> str:
        if name in cls._STR:
            return "str"
        try:
            numbers = [float(v) for v in values if v]
        except ValueError:
            return "str"  # e.g. damping.model, kind, or values with units
        if name in cls._INT and all(x.is_integer() for x in numbers) and all(values):
            return "int"
        return "float"

    @staticmethod
    def _convert(kind: str, v: str) -> Any:
        if kind == "int":
            return int(float(v))
        if kind == "float":
            return float(v) if v else float("nan")
        return v

    def __len__(self) -> int:
        return len(self.rows)

    def __getitem__(self, column: str) -> np.ndarray:
        if column not in self.columns:
            raise KeyError(f"no column {column!r} (columns: {', '.join(self.columns)})")
        return self.array()[column]

    def array(self) -> np.ndarray:
        """The rows as a numpy structured array, one field per column (float64, int64 or str)."""
        dtype = []
        for name, kind in zip(self.columns, self._kinds):
            if kind == "str":
                dtype.append((name, f"U{max([len(r[name]) for r in self.rows] + [1])}"))
            else:
                dtype.append((name, "i8" if kind == "int" else "f8"))
        return np.array([tuple(r[c] for c in self.columns) for r in self.rows], dtype=dtype)

    def to_csv(self, path: Union[str, os.PathLike]) -> None:
        """Writes the CSV text to ``path`` atomically (a temporary file renamed over it)."""
        _write_atomically(os.fspath(path), self.csv)

    def __repr__(self) -> str:
        return f"<geardyn.Table {len(self)} rows x {len(self.columns)} columns>"


def _write_atomically(path: str, text: str) -> None:
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix="." + os.path.basename(path) + ".")
    try:
        with os.fdopen(fd, "w", newline="") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


class Sweep(Table):
    """The result of :meth:`Model.sweep`: the rows of ``geardyn sweep``'s CSV, typed (a :class:`Table`:
    ``point``, one column per parameter, ``status``, the metrics with their units, ``message``),
    and ``report``, the object ``geardyn sweep --json`` prints (counts, failures, wall time,
    argmax of each metric)."""

    def __init__(self, core: Any) -> None:
        super().__init__(core.csv)
        self.report: Dict[str, Any] = core.report

    def __repr__(self) -> str:
        return f"<geardyn.Sweep {len(self)} points, {self.report['points_failed']} failed>"


class Study(Table):
    """The result of :meth:`Model.frc`, :meth:`Model.damping` or :meth:`Model.fit`: ``report``, the
    object the command prints with ``--json`` (its ``output`` null), and the CSV it writes with
    ``--out`` as a :class:`Table` (frc: every point; damping: the FRF curves, with the peak table
    in ``peaks``; fit: the fitted response on the data's grid, empty for ``compare_models``)."""

    def __init__(self, d: Dict[str, Any]) -> None:
        super().__init__(d["csv"])
        self.report: Dict[str, Any] = d["report"]
        self.peaks: Optional[Table] = Table(d["peaks_csv"]) if "peaks_csv" in d else None
        self.notes: List[str] = list(d.get("notes", []))
        """What reading the measured data dropped (fit), one line each."""

    def __repr__(self) -> str:
        return f"<geardyn.Study {len(self)} rows, report keys {sorted(self.report)}>"


class Model:
    """A drivetrain model: a TOML model file with the ``--set`` overrides given so far.

    Build one with :meth:`from_file`, :meth:`from_string` or :meth:`bundled`; change values with
    :meth:`set`. Each analysis method runs what the CLI command of the same name runs on
    ``geardyn COMMAND MODEL --set ...``.
    """

    def __init__(self, core: Any) -> None:
        self._core = core

    @classmethod
    def from_file(cls, path: Union[str, os.PathLike]) -> "Model":
        """Reads a model file (TOML with units; README "Model files")."""
        return cls(_core.Model.from_file(os.fspath(path)))

    @classmethod
    def from_string(cls, text: str, source: str = "<string>") -> "Model":
        """Reads a model from TOML text; ``source`` names it in error messages."""
        return cls(_core.Model.from_string(text, source))

    @classmethod
    def bundled(cls, name: str = "paper2022") -> "Model":
        """A model shipped with geardyn (``data_dir()/NAME.toml``): paper2022, paper2022_as_computed,
        paper2022_road_load, paper2022_backlash, paper2022_mesh_stiffness, gear_pair_backlash, ..."""
        return cls.from_file(os.path.join(data_dir(), name + ".toml"))

    def set(self, key: str, value: Value) -> "Model":
        """Overrides one value, as ``--set KEY=VALUE`` does: ``key`` as in the model file
        (``mesh.main.damping_ratio``, ``shaft.*.damping_ratio``), ``value`` a number or a string
        with a unit (``"15 mm"``). Checked at once: raises InputError and leaves the model unchanged.
        Returns the model, so calls chain."""
        self._core.set(key, value)
        return self

    def copy(self) -> "Model":
        """An independent copy (later ``set`` calls on either do not affect the other)."""
        return Model(self._core.copy())

    @property
    def name(self) -> str:
        """The model's name ([model] name)."""
        return self._core.name

    @property
    def description(self) -> str:
        """The model's description ([model] description)."""
        return self._core.description

    @property
    def source(self) -> str:
        """The file it was read from (or the ``source`` given to from_string)."""
        return self._core.source

    @property
    def text(self) -> str:
        """The TOML text, without the overrides."""
        return self._core.text

    @property
    def overrides(self) -> List[str]:
        """The overrides given so far, as KEY=VALUE."""
        return self._core.overrides

    @property
    def rotors(self) -> List[str]:
        """Rotor names, in the model's order (the theta_*/omega_* columns)."""
        return self._core.rotors

    @property
    def shafts(self) -> List[str]:
        """Shaft names (the shaft_torque_* columns)."""
        return self._core.shafts

    @property
    def meshes(self) -> List[str]:
        """Gear mesh names (the mesh_force_* columns)."""
        return self._core.meshes

    def __repr__(self) -> str:
        extra = f", {len(self.overrides)} overrides" if self.overrides else ""
        return f"<geardyn.Model {self.name!r} from {self.source}{extra}>"

    def simulate(self, solver: Optional[str] = None, t_end: Optional[Value] = None, dt: Optional[Value] = None,
                 rtol: Optional[Value] = None, atol: Optional[Value] = None, method: Optional[str] = None) -> Response:
        """Integrates the model in time: ``geardyn simulate``.

        solver: cvode (default: the model's [simulation] solver), exact, modal or arkode.
        t_end, dt: end time and output step, s (or strings with a unit, ``"500 ms"``).
        rtol, atol: CVODE/ARKODE relative tolerance and absolute tolerance on modal coordinates, rad.
        method: CVODE method, bdf or adams.
        Returns a :class:`Response`. Raises InputError for bad input, SolverError when the solver fails.
        """
        settings = dict(solver=solver, t_end=t_end, dt=dt, rtol=rtol, atol=atol, method=method)
        return Response(_core.simulate(self._core, settings))

    def sweep(self, params: Union[Sequence[str], Mapping[str, Union[str, Sequence[Value]]]] = (),
              points: Optional[Union[str, os.PathLike]] = None,
              damping_models: Optional[Union[str, Sequence[str]]] = None,
              solvers: Optional[Union[str, Sequence[str]]] = None, threads: int = 0, shard: Optional[str] = None,
              journal: Optional[Union[str, os.PathLike]] = None, timings: bool = False,
              progress: Optional[Callable[[int, int], None]] = None) -> Sweep:
        """A parameter sweep: ``geardyn sweep``, with this model's overrides as its ``--set``.

        params: the swept values as ``--param`` takes them: a list of ``"KEY=START:STOP:N"``,
            ``"KEY=START:STOP:Nlog"`` or ``"KEY=v1,v2,..."``, or a dict ``{KEY: "START:STOP:N"}`` or
            ``{KEY: [v1, v2, ...]}`` (Cartesian product, the last key varies fastest).
        points: a CSV file with one parameter set per row instead (``--points``).
        damping_models: run the grid under each damping model, e.g. ``"elements,classical,rayleigh"``.
        solvers: e.g. ``"exact,modal,cvode"`` (default: exact,modal for a linear model).
        threads: worker threads (0 = all cores); shard: ``"I/N"``; journal: a journal file to resume
        from (``--journal``); timings: add wall-time columns.
        progress: called as ``progress(done, total)`` about ten times a second and at the end.
        Ctrl-C (or an exception from ``progress``) stops the sweep once the points in progress are
        done; with a journal, running the same sweep again finishes only the missing points.
        For full speed on several threads call :func:`tune_heap` once first.
        """
        if isinstance(params, Mapping):
            specs = [f"{k}={v if isinstance(v, str) else ','.join(_value_text(x) for x in v)}" for k, v in params.items()]
        else:
            specs = list(params)
        join = lambda x: x if isinstance(x, str) else ",".join(x)
        return Sweep(_core.sweep(self._core, specs, os.fspath(points) if points is not None else None,
                                 join(damping_models) if damping_models is not None else None,
                                 join(solvers) if solvers else "",
                                 threads, shard or "", os.fspath(journal) if journal is not None else "", timings,
                                 progress))

    def frc(self, params: Union[str, Sequence[str]], method: str = "continuation", threads: int = 1,
            monodromy: str = "solver") -> Study:
        """Frequency-response curves of periodic orbits: ``geardyn frc``.

        params: ``"KEY=A:B:N"`` (A and B in the key's unit, Hz for frequencies), or two of them for an
            unforced model's stability chart. method: continuation, sweep-up, sweep-down or all.
        threads: sweeps beside the continuation, chart cells (0 = all cores).
        monodromy: "solver" (exact propagator or CVODES) or "differences".
        Returns a :class:`Study`: ``report`` (branches, bifurcations, jumps, points) and every point.
        """
        specs = [params] if isinstance(params, str) else list(params)
        return Study(_core.frc(self._core, specs, method, threads, monodromy))

    def damping(self, rotor: Optional[str] = None, f_min_hz: float = 0.0, f_max_hz: float = 0.0, points: int = 1200,
                time_domain: bool = True) -> Study:
        """The damping-assumption workbench: ``geardyn damping``. Each damping model side by side
        (modal ratios, FRF peaks and, with ``time_domain``, the model's time scenario) against the
        element dampers.

        rotor: the FRF's input rotor (default: the first). f_min_hz, f_max_hz: the FRF curves' range,
        Hz (0: a third of the lowest / three times the highest elastic mode). points: log-spaced.
        Returns a :class:`Study`: ``report``, the FRF curves, and ``peaks``.
        """
        return Study(_core.damping(self._core, rotor or "", f_min_hz, f_max_hz, points, time_domain))

    def fit(self, measured: Union[str, os.PathLike], params: Sequence[str] = (),
            sigma: Union[Sequence[str], Mapping[str, float]] = (), rotor: Optional[str] = None,
            max_iterations: int = 100, compare_models: bool = False) -> Study:
        """Identifies model values (damping) from measured data: ``geardyn fit``.

        measured: a CSV of t_s and geardyn output columns, or of geardyn frf's columns.
        params: ``"KEY[=GUESS][@LO:HI]"`` as ``--param`` takes them (``"mesh.main.damping_ratio=0.05"``).
        sigma: the noise of a column, ``{"mesh_force_main_N": 5.0}`` or ``["COL=VALUE"]``.
        compare_models: fit under each damping model and rank them by AIC (no params then).
        Returns a :class:`Study`: ``report`` (estimates, standard errors, intervals, residuals) and
        the fitted response. A fit that does not converge raises SolverError, as the CLI fails.
        """
        sig = [f"{k}={_value_text(v)}" for k, v in sigma.items()] if isinstance(sigma, Mapping) else list(sigma)
        return Study(_core.fit(self._core, os.fspath(measured), list(params), sig, rotor or "", max_iterations,
                               compare_models))

    def modes(self, contact: Optional[str] = None) -> Modes:
        """Modal analysis: ``geardyn modes``. contact: for non-linear meshes, the state whose modes
        are wanted: drive (teeth in contact at the mean stiffness, the default), apart (backlash),
        single or double (a rectangular stiffness's one- or two-pair level)."""
        return Modes(_core.modes(self._core, contact))

    def frf(self, rotor: Optional[str] = None, f_min_hz: float = 1.0, f_max_hz: float = 20000.0,
            points: int = 400) -> Frf:
        """Frequency response per unit torque at ``rotor`` (default: the first): ``geardyn frf``,
        ``points`` log-spaced frequencies in [f_min_hz, f_max_hz]. Non-linear meshes are linearised
        about drive-flank contact at their mean stiffness (report["linearised_about"] says so)."""
        return Frf(_core.frf(self._core, rotor, f_min_hz, f_max_hz, points))

    def compare(self, t_end: Optional[Value] = None, dt: Optional[Value] = None, rtol: Optional[Value] = None,
                atol: Optional[Value] = None, fail_above: Optional[float] = None) -> Dict[str, Any]:
        """Every solver on the same grid, errors against the reference: ``geardyn compare``. A linear
        model runs exact (the reference), CVODE and modal superposition (whose error is the classical
        damping assumption's); a model with contact laws runs exact (or CVODE) against CVODE and
        ARKODE with their events paired. Returns the ``--json`` object (relative error = max|error| /
        max|reference|); with ``fail_above`` it has ``fail_above.failed`` as the CLI's exit status 3."""
        settings = dict(t_end=t_end, dt=dt, rtol=rtol, atol=atol)
        return _core.compare(self._core, settings, fail_above)

    def periodic(self, period: Optional[Value] = None, subharmonic: int = 1, samples: int = 400,
                 max_iterations: int = 25, monodromy: str = "solver",
                 from_state: Optional[Union[str, os.PathLike]] = None) -> Orbit:
        """A periodic steady state by shooting, with its Floquet multipliers: ``geardyn periodic``.
        period: the base period, s or with a unit ("2 ms"; default: the excitation's); subharmonic:
        orbits of N base periods; samples over one orbit; monodromy: "solver" or "differences";
        from_state: start Newton from a simulate CSV (its latest row at a whole period). Raises
        SolverError when Newton does not converge within max_iterations, as the CLI fails."""
        d = _core.periodic(self._core, None if period is None else _value_text(period), subharmonic, samples,
                           max_iterations, monodromy, None if from_state is None else os.fspath(from_state))
        return Orbit(d["orbit"], d["report"])
