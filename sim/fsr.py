"""Force-sensing resistors under the feet: contact force → resistance → divider voltage → ADC.

The chain of the thesis (2.2, 3.15, Figure 2.2), one sensor per foot, in leg order:

1. force → resistance: an Interlink FSR 400 follows ``R = R₁ · (F / 1 N)^(−n)`` above its
   actuation force and is open (``open_ohm``, > 10 MΩ) below it (:func:`fsr_resistance_ohm`);
2. resistance → voltage: the FSR from ``supply_v`` to the analog input and R_M = 10 kΩ from the
   input to ground give ``V = supply_v · R_M / (R_M + R)`` (:func:`divider_voltage_v`);
3. voltage → counts: seeded Gaussian noise on the input, then a ``adc_bits`` ADC over
   0…``adc_reference_v`` that rounds and saturates (:func:`adc_counts`).

The constants live in :class:`robot_core.config.FsrConfig`. With the defaults (1.8 V, 10 kΩ):
0 N → 1.8 mV (≈ 4 counts), 0.2 N → 0.16 V, 1 N → 0.53 V, 3 N (a standing foot) → 0.96 V,
10 N → 1.38 V. The thesis's contact test is ``V > contact_threshold_v`` (0.1 V), i.e. a foot
pressing with at least the actuation force.

:class:`FsrSensor` is the :mod:`sim.sensors` plug-in; it reads the force under each sole
(``FOOT_SOLE_FORCE_KEY``: contacts within 45° of the foot's axis, averaged over the control
period; a push on the foot's side against a table's edge does not press it) and fills
``SensorFrame.fsr_voltage_v`` (V, what the ADC reports: counts × LSB) and the sim-only extra
:data:`FSR_ADC_KEY` (counts). Feet without a
sensor (``FsrConfig.legs``) read NaN volts and −1 counts.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hexapod.sim.sensors import FOOT_SOLE_FORCE_KEY, Reading, SensorReadings, SimView
from robot_core.config import FsrConfig
from robot_core.hardware import SensorFrame
from robot_core.hardware.interface import FloatArray
from robot_core.model import LEG_NAMES

IntArray = npt.NDArray[np.int64]

FSR_ADC_KEY = "fsr_adc"
"""Extras key: (6,) int64, the raw ADC reading of each foot (counts), leg order."""


def fsr_resistance_ohm(force_n: npt.ArrayLike, config: FsrConfig) -> FloatArray:
    """FSR resistance (Ω) under normal force ``force_n`` (N); open below the actuation force.

    Monotone non-increasing in force; at the actuation force it jumps from ``open_ohm`` down to
    the power-law curve (the real part's break-over). Negative forces count as none.
    """
    f = np.asarray(force_n, dtype=np.float64)
    pressed = f >= config.actuation_force_n
    safe = np.where(pressed, f, 1.0)
    curve = config.curve_r_at_1n_ohm * safe ** (-config.curve_exponent)
    return np.where(pressed, np.minimum(curve, config.open_ohm), config.open_ohm)


def divider_voltage_v(resistance_ohm: npt.ArrayLike, config: FsrConfig) -> FloatArray:
    """Voltage (V) across R_M of the divider supply → FSR → input → R_M → ground."""
    r = np.asarray(resistance_ohm, dtype=np.float64)
    return np.asarray(config.supply_v * config.divider_ohm / (config.divider_ohm + r))


def fsr_voltage_v(force_n: npt.ArrayLike, config: FsrConfig) -> FloatArray:
    """Noise-free analog input (V) for a foot force (N): the curve and the divider combined."""
    return divider_voltage_v(fsr_resistance_ohm(force_n, config), config)


def adc_counts(voltage_v: npt.ArrayLike, config: FsrConfig) -> IntArray:
    """The ADC's reading (counts, rounded, saturating at 0 and full scale) of ``voltage_v``."""
    v = np.asarray(voltage_v, dtype=np.float64)
    full = config.adc_max_counts
    counts = np.rint(v / config.adc_reference_v * full)
    return np.clip(counts, 0, full).astype(np.int64)


def counts_to_voltage_v(counts: npt.ArrayLike, config: FsrConfig) -> FloatArray:
    """Voltage (V) an ADC reading stands for (what a driver reports)."""
    c = np.asarray(counts, dtype=np.float64)
    return np.asarray(c * config.adc_reference_v / config.adc_max_counts)


def read_fsr(
    force_n: npt.ArrayLike, config: FsrConfig, rng: np.random.Generator | None = None
) -> tuple[FloatArray, IntArray]:
    """ADC voltages (V) and counts for the per-foot forces ``force_n`` (N), with input noise.

    ``rng`` draws the Gaussian input noise of σ = ``config.noise_v``; ``None`` means no noise.
    """
    v = fsr_voltage_v(force_n, config)
    if rng is not None and config.noise_v > 0.0:
        v = v + rng.normal(0.0, config.noise_v, size=v.shape)
    counts = adc_counts(v, config)
    return counts_to_voltage_v(counts, config), counts


class FsrSensor:
    """The six foot FSRs as a :class:`~sim.sensors.SimSensor` plug-in (see the module doc).

    ``gain_spread``: σ of each part's force sensitivity around 1, drawn per reset (the part-to-
    part spread; the foot reads ``gain · F``). ``ideal``: no input noise and no spread (the
    noise-free curve, divider and ADC rounding).
    """

    def __init__(self, config: FsrConfig, gain_spread: float = 0.0, ideal: bool = False) -> None:
        if not (np.isfinite(gain_spread) and 0.0 <= gain_spread < 0.5):
            raise ValueError(f"FSR gain_spread must be in [0, 0.5), not {gain_spread}")
        self.config = config
        self.gain_spread = 0.0 if ideal else gain_spread
        self.ideal = ideal
        self._fitted = np.array([leg in config.legs for leg in LEG_NAMES])
        self._rng = np.random.default_rng(0)
        self.gains: FloatArray = np.ones(len(LEG_NAMES))

    @property
    def provides(self) -> frozenset[Reading]:
        return frozenset({Reading.FSR_VOLTAGE})

    def reset(self, sim: SimView) -> None:
        """Take a noise stream of its own from the simulator's seeded generator; new parts."""
        self._rng = np.random.default_rng(int(sim.rng.integers(2**63)))
        spread = self._rng.normal(0.0, self.gain_spread, len(LEG_NAMES))
        self.gains = np.clip(1.0 + spread, 0.5, 1.5)

    def read(self, sim: SimView, frame: SensorFrame) -> SensorReadings:
        # The sensor under the sole feels the force along the foot's axis, not a push on the
        # foot's side (a backend without that reading gives the plain normal force).
        sole = frame.extras.get(FOOT_SOLE_FORCE_KEY)
        force = np.asarray(frame.foot_force_n if sole is None else sole) * self.gains
        volts, counts = read_fsr(force, self.config, None if self.ideal else self._rng)
        volts = np.where(self._fitted, volts, np.nan)
        counts = np.where(self._fitted, counts, -1)
        return SensorReadings(fsr_voltage_v=volts, extras={FSR_ADC_KEY: counts})
