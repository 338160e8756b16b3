"""Named drives. Their geometry is fixed (not seeded): the same truth for every grade and seed."""

from __future__ import annotations

from landnav.sim.motion import Segment, accelerate, cruise, decelerate, hill, slope, stand, turn


def static(duration_s: float = 600.0) -> list[Segment]:
    """The vehicle parked."""
    return [stand(duration_s)]


A_MAX_M_S2 = 2.0  # peak acceleration and braking of the straight runs: a gentle car


def straight() -> list[Segment]:
    """Straight runs of 10..100 m at up to 20-40 km/h on one road, stopping between runs, like
    the 2004 study's second survey (rest-to-rest runs to ground marks). Speeds are capped so
    that accelerating and braking (raised cosine, peak ``A_MAX_M_S2``) take at most 80 % of
    the run: the 10 m runs stay slower than 20 km/h."""
    segs = [stand(30.0)]
    for i, d in enumerate(range(10, 101, 10)):
        v = min((20.0, 30.0, 40.0)[i % 3] / 3.6, (0.4 * d * A_MAX_M_S2) ** 0.5)
        t_acc = 2 * v / A_MAX_M_S2                 # raised cosine: peak acceleration 2 v / T
        t_cruise = (d - v * t_acc) / v
        segs += [accelerate(t_acc, v * 3.6), cruise(t_cruise), decelerate(t_acc), stand(10.0)]
    return segs


# The road of the 2004 study's second survey was not levelled: its grade changes by about
# half a degree along each run (the grade each run ends on, deg; fixed, not seeded). The
# study's mean removal takes out a constant grade but not a change of grade (see thesis.py).
SURVEY_GRADES_DEG = (0.5, 0.2, 0.5, 0.2, 0.5, 0.25, 0.0, 0.25, 0.0, 0.2)


def survey(grades_deg=SURVEY_GRADES_DEG) -> list[Segment]:
    """The study's survey 2: the straight runs of :func:`straight` (10..100 m, rest to rest),
    the road's grade changing during each run's cruise to the next of ``grades_deg``."""
    segs = []
    runs = iter(grades_deg)
    for s in straight():
        segs.append(slope(s.duration_s, next(runs)) if s.kind == "cruise" else s)
    return segs


_CITY_TURNS = (90.0, -90.0, 90.0, 90.0, -90.0, 180.0, -90.0, -90.0)


def _city_block(turn_deg: float, i: int) -> list[Segment]:
    grade = 3.0 if i % 2 == 0 else -2.5
    return [
        accelerate(8.0, 40.0), cruise(20.0), hill(20.0, grade), decelerate(5.0, 20.0),
        turn(8.0 if abs(turn_deg) < 180 else 14.0, turn_deg),
        accelerate(6.0, 50.0), cruise(30.0), hill(20.0, -grade), decelerate(8.0), stand(15.0),
    ]


def city() -> list[Segment]:
    """About 20 minutes: turns, hills and traffic-light stops, after a one-minute stand."""
    segs = [stand(60.0)]
    for i, a in enumerate(_CITY_TURNS):
        segs += _city_block(a, i)
    return segs


def long(duration_s: float = 3600.0) -> list[Segment]:
    """About an hour (or ``duration_s``, to the nearest 20 minutes): rounds of the city blocks,
    each followed by a highway stretch, three an hour."""
    segs = [stand(60.0)]
    for r in range(max(1, round(3 * duration_s / 3600.0))):
        for i, a in enumerate(_CITY_TURNS):
            segs += _city_block(a, i)
        segs += [accelerate(15.0, 90.0), cruise(30.0), turn(20.0, 30.0 * (-1) ** r), cruise(30.0),
                 hill(30.0, 2.0), decelerate(15.0), stand(10.0)]
    return segs


SCENARIOS = {"static": static, "straight": straight, "survey": survey, "city": city, "long": long}
