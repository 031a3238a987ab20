"""Class height priors of the size-based model (eq. 11's ``H``), with their sources.

Each entry is the mean real-world height (m) of objects of a class and its
spread (one standard deviation, m), which the error propagation of
:mod:`camrange.distance.size` uses. Names are matched case-insensitively;
COCO names (``person``, ``car``, ``motorcycle``, ...) and KITTI names (``Car``,
``Pedestrian``, ``Person_sitting``, ...) are both listed, several as aliases of
one entry. Users extend or override the table through the camera file's
``class_heights_m`` (``name -> [mean_m, sd_m]``), see :func:`class_priors`.

Sources (cited per entry in :data:`CLASS_HEIGHTS_M`):

* ``[KITTI]`` means over the 7481 KITTI object training frames' 3D labels
  (Geiger et al., CVPR 2012), as tabulated in skhadem/3D-BoundingBox
  ``torch_lib/class_averages.txt`` (Car 88484.0 m / 57988 = 1.526 m, ...). The
  spreads are those of the KITTI label distribution as reported in the
  monocular 3D detection literature (car height sd about 0.14 m, Mousavian et
  al. 2017, "3D Bounding Box Estimation Using Deep Learning and Geometry",
  use the class means because the spread is that small); rounded.
* ``[NCD-RisC]`` NCD Risk Factor Collaboration, "A century of trends in adult
  human height", eLife 2016: adult mean stature about 1.71 m (men) and 1.59 m
  (women) worldwide; pooled 1.65 m, sd about 0.10 m, + 0.03 m for shoes.
* ``[MUTCD]`` US Manual on Uniform Traffic Control Devices (2009), sect. 2A.18 and
  2B.05: stop sign 0.75 m octagon mounted with its bottom 1.5-2.1 m above the road
  (top about 2.6 m), traffic signal heads 2.4-5.8 m above the road (a 3-section
  head is about 1.0 m tall; its *box* is the head only).
* ``[NFPA]`` NFPA 291 / AWWA C502 dry-barrel fire hydrants: 0.6-0.9 m above grade.
* ``[EN 581]`` / common park-bench practice: seat 0.45 m, backrest top 0.8-0.9 m.
* ``[vehicle]`` manufacturers' data for typical classes: city bus 3.0-3.2 m, European
  tram 3.3-3.7 m (KITTI Tram 3.53 m), bicycle 1.0-1.1 m (to the handlebar/saddle),
  motorcycle 1.1-1.4 m.
* ``[paper]`` the navigation-aid paper (nfd-monocular-distance), section 4.1:
  both fences 0.86 m (eq. 13, Tables 4-5); the pillar height is not given there,
  0.75 m is the common bollard height (EN 12767 practice), with a wide spread.
"""

from __future__ import annotations

import functools
import operator
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from camrange.errors import class_name_list

__all__ = ["CLASS_HEIGHTS_M", "ClassPrior", "class_name_list", "class_priors", "lookup_priors"]


@dataclass(frozen=True)
class ClassPrior:
    """The height prior of one object class.

    Parameters
    ----------
    mean_m : float
        Mean real height (m), > 0.
    sd_m : float
        One standard deviation of the height over the class (m), >= 0.
    source : str
        Where the numbers come from.
    """

    mean_m: float
    sd_m: float
    source: str

    def __post_init__(self) -> None:
        if not self.mean_m > 0 or not self.sd_m >= 0:
            raise ValueError(f"class prior needs mean_m > 0 and sd_m >= 0, got ({self.mean_m}, {self.sd_m})")


_KITTI = "[KITTI] 3D label mean, spread from the label distribution"
_TABLE: dict[str, ClassPrior] = {
    # people
    "person": ClassPrior(1.68, 0.10, "[NCD-RisC] adult stature 1.65 m + shoes"),
    "pedestrian": ClassPrior(1.76, 0.11, _KITTI + " (KITTI Pedestrian 15869.2/9010)"),
    "person_sitting": ClassPrior(1.27, 0.13, _KITTI + " (KITTI Person_sitting 566.1/444)"),
    "cyclist": ClassPrior(1.74, 0.10, _KITTI + " (KITTI Cyclist 5695.8/3278, rider on bicycle)"),
    # vehicles
    "car": ClassPrior(1.53, 0.14, _KITTI + " (KITTI Car 88484.0/57988)"),
    "van": ClassPrior(2.21, 0.27, _KITTI + " (KITTI Van 12860.0/5828)"),
    "truck": ClassPrior(3.25, 0.45, _KITTI + " (KITTI Truck 7148.9/2200)"),
    "tram": ClassPrior(3.53, 0.18, _KITTI + " (KITTI Tram 3606.6/1022)"),
    "misc": ClassPrior(1.91, 0.60, _KITTI + " (KITTI Misc 3730.8/1958: trailers, segways, ...)"),
    "bus": ClassPrior(3.10, 0.25, "[vehicle] city bus 3.0-3.2 m"),
    "train": ClassPrior(3.60, 0.30, "[vehicle] tram/light rail 3.3-3.9 m"),
    "bicycle": ClassPrior(1.05, 0.10, "[vehicle] bicycle 1.0-1.1 m to the handlebar"),
    "motorcycle": ClassPrior(1.25, 0.15, "[vehicle] motorcycle 1.1-1.4 m"),
    # street furniture
    "bench": ClassPrior(0.85, 0.10, "[EN 581] backrest top 0.8-0.9 m"),
    "fire hydrant": ClassPrior(0.75, 0.10, "[NFPA] dry-barrel hydrant 0.6-0.9 m above grade"),
    "stop sign": ClassPrior(0.75, 0.02, "[MUTCD] 0.75 m (30 in) octagon; the box is the sign face"),
    "traffic light": ClassPrior(1.00, 0.15, "[MUTCD] 3-section 12 in signal head about 1.0 m"),
    "long_fence": ClassPrior(0.86, 0.02, "[paper] fence height 0.86 m (eq. 13, Tables 4-5)"),
    "short_fence": ClassPrior(0.86, 0.02, "[paper] fence height 0.86 m (eq. 13, Tables 4-5)"),
    "pillar": ClassPrior(0.75, 0.15, "[paper] class; height not given, common bollard 0.75 m"),
}
_ALIASES = {
    "people": "person",
    "motorbike": "motorcycle",
    "fire_hydrant": "fire hydrant",
    "stop_sign": "stop sign",
    "traffic_light": "traffic light",
    "fence": "long_fence",
}
for _alias, _target in _ALIASES.items():
    _TABLE[_alias] = _TABLE[_target]

#: Built-in height priors by lower-case class name (COCO and KITTI names, the paper's classes).
CLASS_HEIGHTS_M: Mapping[str, ClassPrior] = MappingProxyType(_TABLE)


def class_priors(user: Mapping[str, tuple[float, float]] | None = None) -> dict[str, ClassPrior]:
    """The built-in table merged with user priors (a camera's ``class_heights_m``).

    Parameters
    ----------
    user : mapping of str to (mean_m, sd_m), optional
        Entries that extend or override the built-in ones (names case-insensitive).

    Returns
    -------
    dict of str to ClassPrior
        Keyed by lower-case name.

    Examples
    --------
    >>> p = class_priors({"Kerb": (0.15, 0.02)})
    >>> p["kerb"].mean_m, p["car"].mean_m
    (0.15, 1.53)
    """
    table = dict(_TABLE)
    for name, (mean, sd) in (user or {}).items():
        table[str(name).strip().lower()] = ClassPrior(float(mean), float(sd), "camera file class_heights_m")
    return table


def _user_key(user: Mapping[str, tuple[float, float]] | None) -> tuple[tuple[str, float, float], ...]:
    return tuple((str(k), float(m), float(sd)) for k, (m, sd) in (user or {}).items())


@functools.lru_cache(maxsize=32)
def _priors_table(user: tuple[tuple[str, float, float], ...]) -> Mapping[str, ClassPrior]:
    """:func:`class_priors` for a hashable form of the user table, cached, read-only."""
    return MappingProxyType(class_priors({k: (m, sd) for k, m, sd in user}))


def lookup_priors(
    class_names: Sequence[str], user: Mapping[str, tuple[float, float]] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Mean and sd (m) of each name's prior; NaN for an unknown class.

    Parameters
    ----------
    class_names : sequence of str, length N
        Not a single str (:func:`class_name_list`).
    user : mapping, optional
        See :func:`class_priors`.

    Returns
    -------
    (numpy.ndarray, numpy.ndarray), shape (N,)
        Means and standard deviations (m).
    """
    class_names = class_name_list(class_names)
    table = _priors_table(_user_key(user))
    unique = list(dict.fromkeys(class_names))
    index = {name: i for i, name in enumerate(unique)}
    values = np.full((len(unique) + 1, 2), np.nan)
    for name, i in index.items():
        prior = table.get(str(name).strip().lower())
        if prior is not None:
            values[i] = (prior.mean_m, prior.sd_m)
    if len(class_names) == 0:
        return np.empty(0), np.empty(0)
    picked = operator.itemgetter(*class_names)(index)  # one C-level pass over the names
    idx = np.asarray(picked if len(class_names) > 1 else [picked], dtype=np.intp)
    return values[idx, 0], values[idx, 1]
