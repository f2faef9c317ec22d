"""Binary encoding of real genes (paper Eq. 13): l bits per gene, most significant bit first."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Tolerance (in code units) absorbing floating error in Eq. 13's truncation, so that
# encode(decode(X)) == X exactly.
_TRUNCATION_TOLERANCE = 1e-9


@dataclass(frozen=True)
class BinaryEncoding:
    """Map reals in [lower, upper] to `bits` bits per gene and back.

    Encoding is Eq. 13, ``X = int((x − Umin)/(Umax − Umin) · (2^l − 1))`` (truncation, clipped to
    [0, 2^l − 1]); decoding is its inverse ``x = Umin + X/(2^l − 1) · (Umax − Umin)``.
    A chromosome is the genes' bit strings concatenated (uint8 0/1 array).
    """

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    bits: int

    def __post_init__(self) -> None:
        if len(self.lower) != len(self.upper):
            raise ValueError("lower and upper must have the same length")
        if self.bits < 1:
            raise ValueError("bits must be >= 1")
        if any(u <= lo for lo, u in zip(self.lower, self.upper, strict=True)):
            raise ValueError("every upper bound must exceed its lower bound")

    @property
    def n_var(self) -> int:
        return len(self.lower)

    @property
    def n_bits(self) -> int:
        return self.n_var * self.bits

    @property
    def levels(self) -> int:
        """Largest code, 2^l − 1."""
        return 2**self.bits - 1

    def _weights(self) -> np.ndarray:
        return 2 ** np.arange(self.bits - 1, -1, -1, dtype=np.int64)

    def encode(self, x: np.ndarray) -> np.ndarray:
        """Reals (n, n_var) → chromosomes (n, n_bits) of uint8 bits."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        lo, hi = np.asarray(self.lower), np.asarray(self.upper)
        scaled = (x - lo) / (hi - lo) * self.levels
        codes = np.clip(np.floor(scaled + _TRUNCATION_TOLERANCE), 0, self.levels).astype(np.int64)
        bits = (codes[..., None] // self._weights()) % 2
        return bits.reshape(len(x), self.n_bits).astype(np.uint8)

    def codes(self, chromosomes: np.ndarray) -> np.ndarray:
        """Chromosomes (n, n_bits) → integer codes X (n, n_var)."""
        c = np.atleast_2d(np.asarray(chromosomes, dtype=np.int64))
        return c.reshape(len(c), self.n_var, self.bits) @ self._weights()

    def decode(self, chromosomes: np.ndarray) -> np.ndarray:
        """Chromosomes (n, n_bits) → reals (n, n_var)."""
        lo, hi = np.asarray(self.lower), np.asarray(self.upper)
        return lo + self.codes(chromosomes) / self.levels * (hi - lo)
