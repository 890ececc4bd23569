"""Foot force sensors on the BeagleBone Black's ADC through Linux IIO (thesis 2.2, 3.15).

Each fitted foot's FSR divider (FSR from the 1.8 V VDD_ADC to the pin, 10 kΩ from the pin to
ground) is read from ``<device>/in_voltage<N>_raw``: 12 bits over 0–1.8 V. The pin must stay
below 1.8 V, which this divider guarantees because it is fed from the ADC's own reference.
The force follows from the FSR power law of :class:`robot_core.config.FsrConfig`
(``R = R₁ · F^−n``), inverted; below the contact threshold the force is 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from robot_core.config import FsrConfig
from robot_core.errors import HardwareError
from robot_core.model import LEG_NAMES, N_LEGS

FloatArray = npt.NDArray[np.float64]
DEFAULT_IIO_DEVICE = "/sys/bus/iio/devices/iio:device0"


@dataclass(frozen=True)
class FootReading:
    counts: FloatArray
    """Raw ADC counts per foot (NaN where no sensor is fitted), in leg order."""
    voltage_v: FloatArray
    force_n: FloatArray


def force_from_voltage(fsr: FsrConfig, volts: float) -> float:
    """Normal force (N) from the divider voltage, by the inverted FSR power law."""
    if not math.isfinite(volts) or volts <= fsr.contact_threshold_v:
        return 0.0
    volts = min(volts, fsr.supply_v * 0.999)
    r_fsr = fsr.divider_ohm * (fsr.supply_v / volts - 1.0)
    return float((r_fsr / fsr.curve_r_at_1n_ohm) ** (-1.0 / fsr.curve_exponent))


class IioFootSensors:
    """Reads one IIO channel per fitted foot; ``channels[leg]`` is None for a foot without."""

    def __init__(
        self,
        fsr: FsrConfig,
        channels: tuple[int | None, ...],
        device: str | Path = DEFAULT_IIO_DEVICE,
    ) -> None:
        if len(channels) != N_LEGS:
            raise HardwareError(f"foot sensor channels: need {N_LEGS} (leg order), got {channels}")
        self.fsr = fsr
        self.channels = channels
        self._files: list[Path | None] = []
        for leg, channel in zip(LEG_NAMES, channels, strict=True):
            if channel is None:
                self._files.append(None)
                continue
            path = Path(device) / f"in_voltage{channel}_raw"
            if not path.exists():
                raise HardwareError(
                    f"foot sensor of {leg}: {path} does not exist (is the BB-ADC overlay "
                    "loaded? see docs/hardware.md)"
                )
            self._files.append(path)

    def read(self) -> FootReading:
        counts = np.full(N_LEGS, np.nan)
        for leg, path in enumerate(self._files):
            if path is None:
                continue
            try:
                counts[leg] = float(int(path.read_text().strip()))
            except (OSError, ValueError) as exc:
                raise HardwareError(
                    f"foot sensor of {LEG_NAMES[leg]}: cannot read {path}: {exc}"
                ) from exc
        volts = counts / self.fsr.adc_max_counts * self.fsr.adc_reference_v
        force = np.array([force_from_voltage(self.fsr, float(v)) for v in volts])
        return FootReading(counts, volts, force)
