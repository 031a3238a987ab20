"""The :class:`Detections` type: parallel arrays of boxes, scores and classes.

Modelled on supervision's ``Detections``: one frozen dataclass of parallel
arrays, indexable by a boolean mask or an index array, with an empty value
``(0, 4)`` that every function accepts. Readers for other formats (YOLO txt,
KITTI, COCO JSON) live in :mod:`camrange.detect.labels`, not on the class.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from camrange.errors import CamrangeError, check_shape, class_name_list

__all__ = ["Detections"]


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, copy=True, order="C")  # never freeze or alias the caller's array
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class Detections:
    """Boxes found in one image, as parallel arrays (row ``i`` is one object).

    Parameters
    ----------
    xyxy : array_like, shape (N, 4), float64, pixels
        ``x_min, y_min, x_max, y_max`` in image pixels (x right, y down, origin
        at the top-left corner of the top-left pixel). NaN is allowed: a box
        the detector could not place; the distance engine gives it a status.
    confidence : array_like, shape (N,), float64
        Score, finite: in ``[0, 1]`` from camrange's detectors (a sigmoid
        probability, or the colour keys' filled fraction), 1 for ground-truth
        labels, and checked to be in ``[0, 1]`` by the label readers (a COCO
        results ``score``, a YOLO txt's 6th column). Not checked here: an API
        caller's scores are kept as given; thresholds only compare them.
    class_id : array_like, shape (N,), int64
        Index into *class_names*; ``0 <= class_id < len(class_names)``. Integers,
        or floats with integer values (``1.0``); bool counts as 0/1.
    class_names : sequence of str
        Name of each class id (``class_names[k]`` is class ``k``), each name once;
        stored as a tuple. A single str is refused, not split into characters.

    Raises
    ------
    ValueError
        On a shape mismatch (naming the parameter), a non-finite confidence,
        a class id that is not an integer or is outside *class_names*; a name
        given twice in *class_names* (a :class:`~camrange.errors.CamrangeError`,
        naming it: ``car`` would map to one of its ids only).
    TypeError
        If *class_names* is a single str or not a sequence, or *class_id* is not
        numeric (str ids).

    Examples
    --------
    >>> d = Detections([[10, 20, 30, 60]], [0.9], [1], ("person", "car"))
    >>> len(d), d.class_name
    (1, ('car',))
    >>> len(d[d.confidence > 0.95])
    0
    """

    xyxy: np.ndarray
    confidence: np.ndarray
    class_id: np.ndarray
    class_names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        xyxy = np.asarray(self.xyxy, dtype=np.float64)
        if xyxy.size == 0:
            xyxy = xyxy.reshape(0, 4)
        confidence = np.asarray(self.confidence, dtype=np.float64).reshape(-1)
        names = _class_names(self.class_names)
        class_id = _class_ids(self.class_id, len(names))
        if xyxy.ndim != 2:
            raise ValueError(f"xyxy: expected shape (N, 4), got {xyxy.shape}")
        check_shape("xyxy", xyxy, (4,))
        n = xyxy.shape[0]
        if confidence.shape != (n,):
            raise ValueError(f"confidence: expected shape ({n},), got {confidence.shape}")
        if class_id.shape != (n,):
            raise ValueError(f"class_id: expected shape ({n},), got {class_id.shape}")
        if np.isinf(xyxy).any():
            raise ValueError("xyxy: boxes must be finite or NaN, got inf")
        if not np.isfinite(confidence).all():
            raise ValueError("confidence: expected finite values")
        object.__setattr__(self, "xyxy", _frozen(xyxy))
        object.__setattr__(self, "confidence", _frozen(confidence))
        object.__setattr__(self, "class_id", _frozen(class_id))
        object.__setattr__(self, "class_names", names)

    @classmethod
    def empty(cls, class_names: Sequence[str] = ()) -> Detections:
        """Return zero detections: ``xyxy`` of shape ``(0, 4)``.

        Examples
        --------
        >>> Detections.empty(("car",)).xyxy.shape
        (0, 4)
        """
        return cls(np.zeros((0, 4)), np.zeros(0), np.zeros(0, np.int64), _class_names(class_names))

    @classmethod
    def _of_valid(
        cls,
        xyxy: np.ndarray,
        confidence: np.ndarray,
        class_id: np.ndarray,
        class_names: tuple[str, ...],
    ) -> Detections:
        """Detections from arrays already valid, without the checks (camrange's own decoders).

        The caller guarantees what ``__post_init__`` checks: ``xyxy`` float64
        ``(N, 4)`` finite or NaN, ``confidence`` float64 ``(N,)`` finite,
        ``class_id`` int64 ``(N,)`` in ``[0, len(class_names))``, all C-contiguous
        arrays it owns (they are made read-only in place, not copied), and
        ``class_names`` a tuple of distinct str (checked once, when the model loads).
        A video frame saves a dozen numpy calls.
        """
        self = object.__new__(cls)
        for name, value in (("xyxy", xyxy), ("confidence", confidence), ("class_id", class_id)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "class_names", class_names)
        return self

    def __len__(self) -> int:
        return int(self.xyxy.shape[0])

    def __getitem__(self, index: np.ndarray | Sequence[int] | Sequence[bool] | slice | int) -> Detections:
        """Select rows by boolean mask ``(N,)``, integer index array, slice or integer.

        An integer gives a :class:`Detections` of length one, never a scalar row.
        """
        if isinstance(index, (bool, np.bool_)):
            raise TypeError(
                f"index: expected a row number, a slice or a boolean mask of shape ({len(self)},), "
                f"got the bool {bool(index)}"
            )
        if isinstance(index, (int, np.integer)):
            index = np.array([index])
        elif not isinstance(index, slice):
            index = np.asarray(index)
            if index.dtype == bool:
                if index.shape != (len(self),):
                    raise IndexError(f"boolean mask: expected shape ({len(self)},), got {index.shape}")
            elif index.size == 0:
                index = index.astype(np.int64)
        return Detections(self.xyxy[index], self.confidence[index], self.class_id[index], self.class_names)

    def __repr__(self) -> str:
        counts: dict[str, int] = {}
        for name in self.class_name:
            counts[name] = counts.get(name, 0) + 1
        return f"Detections(n={len(self)}, {counts})"

    @property
    def class_name(self) -> tuple[str, ...]:
        """Class name of each box, shape ``(N,)``."""
        return tuple(self.class_names[i] for i in self.class_id.tolist())

    @property
    def size_wh(self) -> np.ndarray:
        """Box width and height in pixels, shape ``(N, 2)`` float64."""
        return self.xyxy[:, 2:] - self.xyxy[:, :2]

    def filter_classes(self, names: Iterable[str]) -> Detections:
        """Keep the boxes whose class is one of *names*.

        Parameters
        ----------
        names : iterable of str
            Class names to keep; each must be one of :attr:`class_names`.

        Raises
        ------
        CamrangeError
            If a name is not a class of this model (a user's ``--classes`` typo).
            No boxes are never an error: a label file's frame without objects has
            no class names to check against.

        Examples
        --------
        >>> d = Detections([[0, 0, 1, 1], [0, 0, 2, 2]], [0.5, 0.6], [0, 1], ("person", "car"))
        >>> d.filter_classes(["car"]).class_name
        ('car',)
        """
        if len(self) == 0:
            return self
        ids = class_ids_for(names, self.class_names)
        return self[np.isin(self.class_id, ids)]

    @staticmethod
    def concat(items: Iterable[Detections]) -> Detections:
        """Stack several :class:`Detections` into one (any iterable: a list, a generator).

        Class ids are remapped onto the union of the class names, in order of
        first appearance, so inputs with different name lists combine safely.

        Examples
        --------
        >>> a = Detections([[0, 0, 1, 1]], [0.5], [0], ("car",))
        >>> b = Detections([[0, 0, 2, 2]], [0.7], [0], ("person",))
        >>> c = Detections.concat([a, b])
        >>> c.class_names, c.class_id.tolist()
        (('car', 'person'), [0, 1])
        """
        items = list(items)
        if not items:
            return Detections.empty()
        names: list[str] = []
        index: dict[str, int] = {}
        for det in items:
            for name in det.class_names:
                if name not in index:
                    index[name] = len(names)
                    names.append(name)
        remapped = [
            np.array([index[n] for n in det.class_names], dtype=np.int64)[det.class_id]
            if len(det)
            else np.zeros(0, np.int64)
            for det in items
        ]
        return Detections(
            np.concatenate([d.xyxy for d in items]),
            np.concatenate([d.confidence for d in items]),
            np.concatenate(remapped),
            tuple(names),
        )


def _class_names(class_names: object) -> tuple[str, ...]:
    """*class_names* as a tuple of distinct str; a single str or a non-sequence is a TypeError.

    A name given twice is a :class:`~camrange.errors.CamrangeError` naming it and its
    indices: ``car`` would be the id of one of them only (the last), so that
    :meth:`Detections.filter_classes` and :func:`class_ids_for` dropped the other's boxes.

    Examples
    --------
    >>> _class_names(("person", "car", "car"))
    Traceback (most recent call last):
    ...
    camrange.errors.CamrangeError: class_names: 'car' is given twice (ids 1 and 2): each class needs ...
    """
    names = tuple(map(str, class_name_list(class_names)))
    if len(set(names)) != len(names):
        seen: dict[str, int] = {}
        for i, name in enumerate(names):
            if name in seen:
                raise CamrangeError(
                    f"class_names: {name!r} is given twice (ids {seen[name]} and {i}): "
                    "each class needs its own name"
                )
            seen[name] = i
    return names


def _class_ids(class_id: object, n_names: int) -> np.ndarray:
    """*class_id* as int64 ``(N,)``, each an integer in ``[0, n_names)``, checked before the cast.

    Checking the values as given (not after ``astype``) keeps 1e20 or a huge uint64
    from wrapping round to a negative id, and 0.7 from becoming class 0.
    """
    raw = np.asarray(class_id)
    if raw.dtype.kind not in "biuf":
        raise TypeError(f"class_id: expected integers, got an array of {raw.dtype}")
    flat = raw.reshape(-1)
    if flat.size:
        if raw.dtype.kind == "f":
            bad = ~np.isfinite(flat) | (flat % 1 != 0)
            if bad.any():
                raise ValueError(f"class_id: expected integers, got {flat[np.argmax(bad)]}")
        lo, hi = flat.min().item(), flat.max().item()
        if lo < 0 or hi >= n_names:
            raise ValueError(
                f"class_id: expected values in [0, {n_names}) for {n_names} class names, "
                f"got range [{lo}, {hi}]"
            )
    return flat.astype(np.int64)


def class_ids_for(names: Iterable[str], class_names: Sequence[str]) -> np.ndarray:
    """Class ids of *names* in *class_names*, shape ``(K,)`` int64.

    A name is matched as written, else regardless of case where that is one
    class (``car`` is KITTI's ``Car``, as the class height priors read it).

    Raises
    ------
    CamrangeError
        Naming the unknown classes and a few of the known ones.
    TypeError
        If *names* is a single str (``"car"`` would be the classes ``'c', 'a', 'r'``).

    Examples
    --------
    >>> class_ids_for(["car", "Pedestrian"], ("Car", "Van", "Pedestrian")).tolist()
    [0, 2]
    """
    wanted = [str(n).strip() for n in class_name_list(names, "names")]
    lookup = {n: i for i, n in enumerate(class_names)}
    folded: dict[str, list[int]] = {}
    for i, n in enumerate(class_names):
        folded.setdefault(n.casefold(), []).append(i)
    for n in wanted:
        if n not in lookup and len(folded.get(n.casefold(), ())) == 1:
            lookup[n] = folded[n.casefold()][0]
    unknown = [n for n in wanted if n not in lookup]
    twice = next((n for n in unknown if len(folded.get(n.casefold(), ())) > 1), None)
    if twice is not None:  # 'CAR' with both 'car' and 'Car': which one is meant?
        matches = " and ".join(repr(class_names[i]) for i in folded[twice.casefold()])
        raise CamrangeError(
            f"class {twice!r} matches {matches}, which differ only by case: write one as it is"
        )
    if unknown:
        known = ", ".join(class_names[:12]) + (", ..." if len(class_names) > 12 else "")
        raise CamrangeError(f"unknown class {', '.join(map(repr, unknown))}; classes are: {known}")
    return np.array([lookup[n] for n in wanted], dtype=np.int64)
