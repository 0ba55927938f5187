"""Small Discrete and Box spaces with the gymnasium interface that pshield's
environment uses (``sample``, ``contains``, ``seed``, ``shape``, ``dtype``),
drawing from models/rng.hpp's generator: the same seed, the same samples.
No dependency on gymnasium."""

from ._numpy import LazyNumpy, is_integer

np = LazyNumpy(globals())

from . import _pshield
from ._errors import ArgumentError


def _check_seed(seed):
    if not is_integer(seed) or seed < 0 or seed >= 2**64:
        raise ArgumentError(f"seed: expected an integer in [0, 2^64), got {seed!r}")
    return int(seed)


class Space:
    def __init__(self, shape, dtype, seed=None):
        self.shape = shape
        self.dtype = np.dtype(dtype)
        self._rng = _pshield.Rng(0 if seed is None else _check_seed(seed))

    def seed(self, seed=None):
        """Reseed the space's generator (None: seed 0); returns [seed]."""
        seed = 0 if seed is None else _check_seed(seed)
        self._rng = _pshield.Rng(seed)
        return [seed]

    def __contains__(self, x):
        return self.contains(x)


class Discrete(Space):
    """The integers start .. start + n - 1 (an agent's actions: 0 stay, 1 up,
    2 down, 3 left, 4 right, then the diagonals for 8-connected agents)."""

    def __init__(self, n, seed=None, start=0):
        if not is_integer(n) or n < 1:
            raise ArgumentError(f"Discrete: n must be a positive integer, got {n!r}")
        self.n = int(n)
        self.start = int(start)
        super().__init__((), np.int64, seed)

    def sample(self, mask=None):
        """A uniform draw (an int); with ``mask`` (n int8 entries, 1 = allowed),
        uniform among the allowed values (start when none is)."""
        if mask is None:
            return self.start + self._rng.below(self.n)
        mask = np.asarray(mask)
        if mask.shape != (self.n,) or mask.dtype.kind not in "iub":
            raise ArgumentError(f"mask: expected shape ({self.n},) of 0/1, got {mask.shape} {mask.dtype}")
        allowed = np.flatnonzero(mask)
        if allowed.size == 0:
            return self.start
        return self.start + int(allowed[self._rng.below(allowed.size)])

    def contains(self, x):
        if isinstance(x, (bool, np.bool_)):
            return False
        if isinstance(x, np.ndarray):
            if x.shape != () or x.dtype.kind not in "iu":
                return False
            x = int(x)
        if not is_integer(x):
            return False
        return self.start <= int(x) < self.start + self.n

    def __repr__(self):
        return f"Discrete({self.n})" if self.start == 0 else f"Discrete({self.n}, start={self.start})"

    def __eq__(self, other):
        return isinstance(other, Discrete) and other.n == self.n and other.start == self.start


class Box(Space):
    """Integer arrays of a fixed shape with every entry in [low, high]
    (pshield's observations: int32)."""

    def __init__(self, low, high, shape, dtype=None, seed=None):
        self.low = int(low)
        self.high = int(high)
        if self.low > self.high:
            raise ArgumentError(f"Box: low {low} > high {high}")
        super().__init__(tuple(int(s) for s in shape), np.int32 if dtype is None else dtype, seed)

    def sample(self):
        size = int(np.prod(self.shape)) if self.shape else 1
        draws = self._rng.integers(self.low, self.high + 1, size)
        return draws.astype(self.dtype).reshape(self.shape)

    def contains(self, x):
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x)
            except Exception:
                return False
        if x.shape != self.shape or x.dtype.kind not in "iu":
            return False
        return bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self):
        return f"Box({self.low}, {self.high}, {self.shape}, {self.dtype})"

    def __eq__(self, other):
        return (
            isinstance(other, Box)
            and other.shape == self.shape
            and other.low == self.low
            and other.high == self.high
            and other.dtype == self.dtype
        )
