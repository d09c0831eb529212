"""Small vector helpers and geometric oracles shared by the end-to-end tests (independent of
dupin's own code)."""
import math


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def norm(a):
    return math.sqrt(dot(a, a))


def circle_distance(a, b, c, d):
    """Distance of d from the circle through a, b, c (the line if they are collinear)."""
    u, v = sub(b, a), sub(c, a)
    w = cross(u, v)
    w2 = dot(w, w)
    span2 = max(dot(u, u), dot(v, v))
    if w2 <= 1e-18 * span2 * span2:  # collinear: the straight line is the limit of a circle
        e = u if dot(u, u) >= dot(v, v) else v
        q = sub(d, a)
        t = dot(q, e) / dot(e, e)
        return norm([q[k] - t * e[k] for k in range(3)])
    t = cross([dot(u, u) * vv - dot(v, v) * uu for uu, vv in zip(u, v)], w)
    centre = [a[k] + t[k] / (2 * w2) for k in range(3)]
    r = norm(sub(a, centre))
    n = [x / math.sqrt(w2) for x in w]
    q = sub(d, centre)
    h = dot(q, n)
    return math.hypot(h, norm([q[k] - h * n[k] for k in range(3)]) - r)
