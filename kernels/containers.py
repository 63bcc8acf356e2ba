"""The kernels' named containers: what a run is given, what it carries, what it returns.

NamedTuples of floats and of arrays compile in Numba, cross the boundary to Python both
ways and hit Numba's on-disk cache (a ``jitclass`` does not cache). A kernel takes a handful
of these instead of fifteen positional arrays, in the manner of diffrax's solver ``State``.
They are values: :func:`kernels.point.single_run.advance` returns a new :class:`State` (its arrays
updated in place, its scalars new), so no slot of a flat array needs an index constant.

The batched kernel keeps the same fields in one flat buffer (``kernels.lanes.block``); its rows
are numbered from these classes' ``_fields``.
"""

from typing import NamedTuple

import numpy as np

SCHEME_MONOLITHIC = 0  # contact and slider solved together, in closed form (numerics §5)
SCHEME_STAGGERED = 1  # the seed's (3.7)–(3.8): beam with the slider frozen, then the slider
FORCING_CONSISTENT = 0  # the clamp moves with φ in the stencil (numerics §3)
FORCING_PAPER = 1  # the seed's transformed variable ū = u − ηφ
# Constants.split: a step that crosses a stop is taken in two parts (numerics §11), its tangent
# the flow's (SPLIT_FLOW: Lyapunov exponents) or the discrete map's own (SPLIT_MAP: Newton on
# periodic orbits, numerics §13)
SPLIT_FLOW = 1.0
SPLIT_MAP = 2.0


class Model(NamedTuple):
    """The model's parameters (numerics §1), named as in the paper."""

    omega: float  # drive frequency ω of φ(t) = E sin ωt
    E: float  # drive amplitude
    m: float  # slider mass
    kappa: float  # stop stiffness κ
    d: float  # Kelvin–Voigt viscosity
    g1: float  # gap to the stop at x − g1
    g2: float  # gap to the stop at x + g2
    x0: float  # slider initial position
    xdot0: float  # slider initial velocity
    a2: float  # a² = EI/(Aρ)
    u0: float = 0.0  # initial tip displacement: the beam starts in its first discrete mode
    v0: float = 0.0  # shape with this tip displacement and velocity (constants.first_mode)
    F_r: float = 0.0  # Coulomb friction limit μ_r·N_r of the slider on the rail (numerics §14)
    c_r: float = 0.0  # viscous damping of the slider on the rail
    k_r: float = 0.0  # spring holding the slider to x = 0 on the rail
    c_s: float = 0.0  # damping of the stops (Kelvin–Voigt: κ·penetration + c_s·its rate, ≥ 0)


# a sweep point is one row of these parameters (the fields of Model, in its order), so
# that any of them can be a grid axis; PARAM.m == 2, …
Params = NamedTuple("Params", [(name, int) for name in Model._fields])
PARAM = Params(*range(len(Model._fields)))
N_PARAMS = len(PARAM)


class Numerics(NamedTuple):
    """How one run is discretised (numerics §2–5)."""

    M: int  # unknowns u_0 … u_{M−1}, h = 1/M
    dt: float  # the time step Δt
    alpha: float  # HHT α ∈ [−⅓, 0]
    scheme: int  # SCHEME_MONOLITHIC or SCHEME_STAGGERED
    forcing: int  # FORCING_CONSISTENT or FORCING_PAPER


class Constants(NamedTuple):
    """Everything a step needs that does not change during a run (``constants.prepare``;
    ``coefficients.with_step`` gives those of a step of another length)."""

    dt: float
    c1: float  # Δt²(½ − β)
    c2: float  # Δt(1 − γ)
    bdt2: float  # βΔt²
    gdt: float  # γΔt
    zu: float  # the bracket of r is zu·u + zv·v + za·a, with 1/h⁴ folded in
    zv: float
    za: float
    alpha: float
    opa: float  # 1 + α
    two_h: float  # 2/h: the tip row's share of a point force (half-cell lumped mass)
    a2: float
    dbar: float  # d̄ = a²d
    E: float
    omega: float
    kappa: float
    g1: float
    g2: float
    inv_m: float  # 1/m_e, m_e = m + (1+α)(γΔt c_r + βΔt² k_r) the slider's effective mass
    alpha_m: float  # α/m_e
    q: float  # the contact equation's s = p − q·fc (numerics §5)
    inv_q_kappa: float  # 1/(q + 1/κ): fc = (p − g)/(q + 1/κ), exact up to κ = ∞
    cf: float  # factor of fc in the new acceleration
    cos_dt: float  # the rotation by ωΔt that advances the drive phase
    sin_dt: float
    scheme: float  # SCHEME_* (a float: every field of this tuple is one)
    forcing: float  # FORCING_*
    f_lo: float  # the first row the support forcing touches
    h: float
    m: float
    split: float  # 0, SPLIT_FLOW or SPLIT_MAP: events located inside the step (step.events)
    F_r: float  # the rail's friction limit, damper and spring, the stops' damping (§14)
    c_r: float
    k_r: float
    c_s: float
    cs_k: float  # c_s/κ
    q_b: float  # q with the slider held (stuck): the beam's compliance alone
    inv_qb_kappa: float  # inv_q_kappa of q_b
    inv_mass: float  # 1/m (the friction's impulse, rail.slip)


class Factors(NamedTuple):
    """The pre-factored matrix and the vectors of one run (numerics §4)."""

    ul: np.ndarray  # (5, M): banded.ul_factor of S = I − (1+α)(βΔt²a² + γΔt d̄)ℍ
    w: np.ndarray  # S⁻¹e₀: the tip's response to a unit contact force
    fa: np.ndarray  # forcing shapes: the α-weighted support forcing is fa·Φ'' + fb·G
    fb: np.ndarray


class State(NamedTuple):
    """The state carried from step to step (and between calls of single_run.advance)."""

    u: np.ndarray  # beam displacement (ū in the paper variant), velocity, acceleration
    v: np.ndarray
    a: np.ndarray
    n: int  # steps taken since t = 0
    x: float  # slider position, velocity, acceleration
    xd: float
    xa: float
    fc: float  # contact force of the tip on the slider (numerics §1)
    xprev: float  # x_{n−1}, for the staggered scheme's central difference
    cos: float  # cos ωt_n, sin ωt_n
    sin: float
    g_old: float  # a²φ + d̄φ' at t_n (the α-weighted support terms)
    p2_old: float  # φ'' at t_n
    support_work: float  # work done by the support since t = 0 (with energy terms)
    viscous_loss: float  # energy lost to viscosity since t = 0


class Stats(NamedTuple):
    """Impact and motion statistics accumulated over the steps of single_run.advance."""

    steps: float
    impacts: float  # contact onsets
    contact_steps: float
    fc_pos_max: float  # largest fc > 0 (stop x + g2)
    fc_neg_max: float  # largest −fc (stop x − g1)
    tip_min: float
    tip_max: float
    tip_sq: float  # Σ u₀²
    x_min: float
    x_max: float
    # impact velocity: |u_t(0) − ẋ| at the last step before a contact onset (the approach)
    impact_speed_sum: float
    impact_speed_max: float
    stick_steps: float  # steps that end with the slider stuck to the rail (numerics §14)


class Tangents(NamedTuple):
    """Tangent vectors δz = (δu, δv, δa, δx, δẋ, δẍ, δfc) that single_run.advance carries with the
    state through the exact derivative of its step (numerics §9), renormalised by modified
    Gram–Schmidt every ``every`` steps (``kernels.step.tangent``). Zero vectors: none."""

    beam: np.ndarray  # (k, 3, M): δu, δv, δa
    slider: np.ndarray  # (k, 4): δx, δẋ, δẍ, δfc
    every: int  # steps between renormalisations (a drive period)
    countdown: np.ndarray  # (1,) int64: steps to the next one, carried from call to call
    sums: np.ndarray  # (k,) Σ log of the vectors' norms at the renormalisations counted
    counting: np.ndarray  # (1,) int64: 1 while the renormalisations add to ``sums``
    history: np.ndarray  # (rows, k): ``sums`` after each renormalisation (zero rows: none)
    written: np.ndarray  # (1,) int64: rows of ``history`` written
    v_scale: float  # the norm's weight of velocities, 1/ω_ref (numerics §9: any fixed norm)
    # (2, bits, D, D): A, A², A⁴, … of one whole step's derivative free (0) and in contact
    # (1), D = 3M + 4, to apply a run of such steps at once (``tangent.defer_step``); with
    # no rows, each step goes through ``hht.tangent_step``
    powers: np.ndarray
    run: np.ndarray  # (2,) int64: whole steps deferred, not yet on the vectors, and their side


class Record(NamedTuple):
    """What single_run.advance records: a sample row every ``every`` steps (and the beam), and
    each impact as an event (``record.impact_event``)."""

    every: int
    samples: np.ndarray  # (rows, len(SAMPLE_COLUMNS)); zero rows: nothing recorded
    snaps: np.ndarray  # (rows, M + 1) for the whole beam, or zero rows
    energy: bool  # the energy terms, and the per-step work integrals
    events: np.ndarray  # (rows, len(EVENT_COLUMNS)); zero rows: no events recorded
    # (3,) int64: events closed in ``events``, 1 while events[closed] is an open contact,
    # onsets not recorded for want of rows
    event_count: np.ndarray
    sticks: np.ndarray  # (rows, len(STICK_COLUMNS)): the slider's stick phases on the rail
    stick_count: np.ndarray  # (3,) int64: as event_count, of the stick phases


# the columns of an impact event (a contact onset to its release), as the run's variables
EVENT_COLUMNS = (
    "impact_time",  # the onset: where the free-flight gap crosses the stop, within the step
    "impact_stop",  # +1: the stop at x + g2 (fc > 0), −1: the stop at x − g1
    "impact_tip_velocity",  # u_t(0) at the last step before the onset (the approach)
    "impact_slider_velocity",  # ẋ there
    "impact_duration",  # to where the gap crosses the stop back; NaN: in contact at the end
    "impact_peak_force",  # largest |fc| over the contact
)
EventColumns = NamedTuple("EventColumns", [(name, int) for name in EVENT_COLUMNS])
EVENT = EventColumns(*range(len(EVENT_COLUMNS)))


N_EVENT_COLUMNS = len(EVENT_COLUMNS)


# the columns of a stick phase of the slider on the rail (F_r > 0, numerics §14): from the
# step it comes to rest in to the step it slips again (record.stick_event)
STICK_COLUMNS = (
    "stick_time",  # the onset: where the slider's velocity reaches 0, within the step
    "stick_position",  # x where it is held
    "stick_slider_velocity",  # ẋ at the step's start (the slip that ends; 0 from rest)
    "stick_duration",  # to the start of the step it slips in; NaN: stuck at the end
    "stick_peak_force",  # largest |friction force| that holds it, ≤ F_r
)
StickColumns = NamedTuple("StickColumns", [(name, int) for name in STICK_COLUMNS])
STICK = StickColumns(*range(len(STICK_COLUMNS)))
N_STICK_COLUMNS = len(STICK_COLUMNS)


# the columns of a recorded sample row, named as the run's output variables
SAMPLE_COLUMNS = (
    "tip",
    "tip_velocity",
    "slider",
    "slider_velocity",
    "contact_force",
    "support",
    "kinetic_energy",
    "elastic_energy",
    "contact_energy",
    "slider_energy",
    "support_work",
    "viscous_dissipation",
)
SampleColumns = NamedTuple("SampleColumns", [(name, int) for name in SAMPLE_COLUMNS])
COLUMN = SampleColumns(*range(len(SAMPLE_COLUMNS)))  # COLUMN.tip == 0, …
FIRST_ENERGY_COLUMN = COLUMN.kinetic_energy


class ChunkConfig(NamedTuple):
    """A chunk of sweep points: what every point shares (sweep.engine.compute builds it)."""

    M: int
    scheme: int
    forcing: int
    alpha: float
    dt: float  # the largest step; each point takes the largest Δt_p ≤ dt fitting its period
    transient_periods: int
    record_periods: int
    samples_per_period: int
    period_max: int
    period_tol: float
    max_resolution: float  # > 0: cap Δt_p·√(κ(2/h + 1/m)) at it
    steady_tol: float  # the stroboscopic state repeats within this, relative (summaries.settled)
    max_transient_periods: int  # the transient grows in blocks of transient_periods up to this
    lyapunov_count: int  # tangent vectors per point (kernels.step.tangent); 0: none
    step_divisor: int  # 1; 2 for the refined run at Δt_p/2 (numerics refine)


class Lines(NamedTuple):
    """The order a chunk's points run in: line j is ``order[first[j] : first[j + 1]]``,
    each point of a line starting from the final state of the one before it (numerics §10);
    without continuation every point is a line of its own."""

    first: np.ndarray  # (n_lines + 1,) int64 offsets into order
    order: np.ndarray  # (n,) int64 point numbers, in the order each line runs them


class Starts(NamedTuple):
    """Given initial states: point p starts from row ``index[p]`` (−1: its own, from its
    parameters), a state at drive phase 0 such as a sweep file's ``final_*`` variables."""

    index: np.ndarray  # (n,) int64
    beam: np.ndarray  # (k, 3, M): u, v, a
    slider: np.ndarray  # (k, 4): x, ẋ, ẍ, fc


class ChunkOutputs(NamedTuple):
    """What the chunk kernels fill, one row per point (summaries.chunk_outputs allocates)."""

    tip_amplitude: np.ndarray
    tip_rms: np.ndarray
    slider_range: np.ndarray
    slider_drift: np.ndarray
    impacts_per_period: np.ndarray
    contact_fraction: np.ndarray
    max_penetration: np.ndarray
    max_contact_force: np.ndarray
    mean_impact_velocity: np.ndarray  # over the window's onsets; 0 without impacts
    max_impact_velocity: np.ndarray
    stick_fraction: np.ndarray  # share of the window's steps ending with the slider stuck
    time_step: np.ndarray
    contact_resolution: np.ndarray
    tips: np.ndarray  # (n, record_periods·samples_per_period) tip samples of the window
    strobe: np.ndarray  # (n, record_periods + 1, 4) tip, tip velocity, gap, slider at period ends
    periods: np.ndarray  # (n,) int32
    codes: np.ndarray  # (n,) int8 status
    transient_used: np.ndarray  # (n,) int32 drive periods of transient run
    steady: np.ndarray  # (n,) int8: 1 if the window began on a repeating stroboscopic state
    final_beam: np.ndarray  # (n, 3, M) u, v, a at the window's end (drive phase 0)
    final_slider: np.ndarray  # (n, 4) x, ẋ, ẍ, fc there
    lyapunov: np.ndarray  # (n, lyapunov_count) the largest exponents over the window, 1/time
    lyapunov_error: np.ndarray  # (n, lyapunov_count) their standard errors (block means)


class Window(NamedTuple):
    """How one point's run ended, for summaries.finish_point."""

    dt: float  # its Δt_p
    code: int  # its status
    x_start: float  # slider at the window's start and end
    x_end: float
    transient_used: int  # drive periods of transient before the window
    steady: int  # 1 if the last transient block repeated (summaries.settled)


# Δt·√(κ(2/h + 1/m)) up to which impacts are resolved (numerics §8: "keep ≲ 0.1 for accuracy").
# The one threshold: the sweep's default cap on Δt_p, its contact_under_resolved flag,
# simulate's warning and the contact_resolution long name all use it.
RESOLVED_CONTACT = 0.1


# λ₁² of the clamped–free beam: ω₁ = λ₁²·a (numerics §6), the norm's velocity scale
LAMBDA1_SQUARED = 3.5160152
