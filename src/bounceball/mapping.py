"""The impact return map (4.5)-(4.7) as an event loop, compiled with numba.

State between flights: the cycle index ``k`` and phase ``theta`` in [0, 2 pi)
of a take-off (absolute phase ``phi = 2 pi k + theta``; keeping ``k`` apart
keeps ``theta`` at full precision after millions of cycles) and the take-off
velocity ``u`` relative to the plate. One call of :func:`advance` is one
flight: exact first landing (:mod:`bounceball.flight`), the impact law with
sticking and chattering (:mod:`bounceball.impact`), and riding the plate up
to the next take-off.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .flight import TWO_PI, first_landing, max_separation
from .impact import BOUNCE, REST, land, ride

FAIL = -1  # outcome code of a flight the landing solver could not finish (a bug)
# status codes of the kernels (the Python layer turns them into results or errors)
OK = 0
SOLVER_FAILED = 1
RIDES = 2     # the motion rides the plate (superstable: exponent -inf)
GRAZES = 3    # an exactly grazing impact makes the map singular (exponent +inf)


@njit(cache=True, inline="always")
def normalize(k, theta):
    """Carry whole cycles of ``theta`` into ``k``; returns ``(k, theta in [0, 2 pi))``."""
    n = math.floor(theta / TWO_PI)
    theta -= n * TWO_PI
    if theta >= TWO_PI:
        theta -= TWO_PI
        n += 1
    if theta < 0.0:
        theta = 0.0
    return k + np.int64(n), theta


@njit(cache=True)
def prepare_start(k, theta, u, gamma):
    """Bring a start state to its first take-off: a ball placed on the plate
    with ``u == 0`` that cannot leave rides until (7.3) lets it go.
    Returns ``(k, theta, wait)``; ``wait = inf`` if it never leaves."""
    k, theta = normalize(k, theta)
    if u == 0.0:
        tau, _, _ = first_landing(theta, 0.0, gamma, 1e-13)
        if tau == 0.0:
            return ride(k, theta, gamma)
    return k, theta, 0.0


@njit(cache=True)
def advance(k, theta, u, gamma, restitution, tol, chatter_tol):
    """One flight from take-off ``(k, theta, u)`` to the next take-off.

    Returns
    -------
    k_l, theta_l : landing cycle and phase
    tau : flight duration (phase)
    w : relative velocity just before impact
    outcome : BOUNCE, CHATTER, STICK or REST (rides forever, Gamma <= 1)
    k_n, theta_n, u_n : next take-off
    wait : phase between landing and next take-off (chattering + riding)
    steps : solver steps spent on the flight (``< 0``: the solver failed and
        ``outcome`` is ``FAIL``; the state is returned unchanged)
    """
    tau, w, steps = first_landing(theta, u, gamma, tol)
    if steps < 0:
        return k, theta, tau, w, FAIL, k, theta, u, 0.0, steps
    k_l, theta_l = normalize(k, theta + tau)
    outcome, u_n, t_acc = land(theta_l, w, gamma, restitution, chatter_tol)
    if outcome == BOUNCE:
        return k_l, theta_l, tau, w, outcome, k_l, theta_l, u_n, 0.0, steps
    kr, thr = normalize(k_l, theta_l + t_acc)
    k_n, theta_n, wait = ride(kr, thr, gamma)
    if wait == math.inf:
        outcome = REST
    return k_l, theta_l, tau, w, outcome, k_n, theta_n, 0.0, t_acc + wait, steps


@njit(cache=True)
def run_orbit(gamma, restitution, k0, theta0, u0, n_flights, tol, chatter_tol, want_apex):
    """Iterate the map for ``n_flights`` flights and record every one.

    Returns the per-flight arrays (take-off cycle, phase, relative velocity;
    landing cycle, phase, relative velocity; flight duration; outcome; wait;
    apex; solver steps), ``n_done`` (< n_flights if the ball came to rest for
    good or the solver failed), the initial wait on the plate (``inf``: never
    leaves) and a status (``OK`` or ``SOLVER_FAILED`` on flight ``n_done``).
    """
    to_k = np.zeros(n_flights, np.int64)
    to_theta = np.zeros(n_flights)
    to_u = np.zeros(n_flights)
    la_k = np.zeros(n_flights, np.int64)
    la_theta = np.zeros(n_flights)
    la_w = np.zeros(n_flights)
    tau_arr = np.zeros(n_flights)
    outcome_arr = np.zeros(n_flights, np.int8)
    wait_arr = np.zeros(n_flights)
    apex_arr = np.zeros(n_flights)
    steps_arr = np.zeros(n_flights, np.int32)
    k, theta, wait0 = prepare_start(k0, theta0, u0, gamma)
    n_done = 0
    status = OK
    if wait0 < math.inf:
        u = u0
        for i in range(n_flights):
            to_k[i] = k
            to_theta[i] = theta
            to_u[i] = u
            (k_l, theta_l, tau, w, outcome, k, theta, u, wait, steps) = advance(
                k, theta, u, gamma, restitution, tol, chatter_tol)
            if outcome == FAIL:
                status = SOLVER_FAILED
                break
            la_k[i] = k_l
            la_theta[i] = theta_l
            la_w[i] = w
            tau_arr[i] = tau
            outcome_arr[i] = outcome
            wait_arr[i] = wait
            steps_arr[i] = steps
            if want_apex:
                apex_arr[i] = max_separation(to_theta[i], to_u[i], gamma, tau)
            n_done = i + 1
            if outcome == REST:
                break
    return (to_k, to_theta, to_u, la_k, la_theta, la_w, tau_arr, outcome_arr, wait_arr,
            apex_arr, steps_arr, n_done, wait0, status)


@njit(cache=True)
def tangent_map(u, tau, w, theta1, gamma, restitution):
    """Jacobian of the take-off map ``(phi_{n-1}, V_{n-1}) -> (phi_n, V_n)``
    for a bounce: implicit differentiation of (4.6), then of (4.7).

    With ``dG/dphi_n = w`` (relative impact velocity) and ``dG/dphi_{n-1} = tau - u``,
    ``dG/dV = tau``. Returns ``(j11, j12, j21, j22)``.
    """
    dphi_dphi0 = -(tau - u) / w
    dphi_dv = -tau / w
    s1 = gamma * math.sin(theta1)
    e = restitution
    j21 = e * (dphi_dphi0 - 1.0) - (1.0 + e) * s1 * dphi_dphi0
    j22 = -e + e * dphi_dv - (1.0 + e) * s1 * dphi_dv
    return dphi_dphi0, dphi_dv, j21, j22


@njit(cache=True)
def lyapunov_kernel(gamma, restitution, k0, theta0, u0, n_transient, n_record, n_blocks,
                    tol, chatter_tol):
    """Largest Lyapunov exponent of the map per impact (natural log), by blocks.

    A tangent vector is carried through every bounce by :func:`tangent_map`
    and renormalised each impact (Benettin et al. 1980); it starts at the
    take-off and is restarted after any flight that ends riding the plate.
    After ``n_transient`` flights the logarithms of its stretch factors over
    the next ``n_record`` flights are summed in ``n_blocks`` consecutive
    blocks (the last block takes the remainder), so the caller gets the mean
    and its standard error from the spread of the block means.

    Returns
    -------
    sums, lengths : ndarray
        Sum of ``log |stretch|`` and number of impacts in each block.
    status : int
        ``OK``; ``RIDES`` if a recorded flight sticks, chatters or rests
        (the map forgets the state: superstable, exponent ``-inf``);
        ``GRAZES`` for an exactly grazing recorded impact (``w = 0``:
        singular, ``+inf``); ``SOLVER_FAILED``.
    n_done : int
        Flights computed.
    """
    sums = np.zeros(n_blocks)
    lengths = np.zeros(n_blocks, np.int64)
    block = max(n_record // n_blocks, 1)
    k, theta, wait = prepare_start(k0, theta0, u0, gamma)
    if wait == math.inf:
        return sums, lengths, RIDES, 0
    u = u0
    x1 = 1.0
    x2 = 0.0
    for i in range(n_transient + n_record):
        u_prev = u
        (k_l, theta_l, tau, w, outcome, k, theta, u, wait, steps) = advance(
            k, theta, u, gamma, restitution, tol, chatter_tol)
        if outcome == FAIL:
            return sums, lengths, SOLVER_FAILED, i
        recording = i >= n_transient
        if outcome != BOUNCE:
            if recording or outcome == REST:
                return sums, lengths, RIDES, i + 1
            x1 = 1.0  # the state was forgotten: start a new tangent vector
            x2 = 0.0
            continue
        if w == 0.0:
            if recording:
                return sums, lengths, GRAZES, i + 1
            x1 = 1.0
            x2 = 0.0
            continue
        j11, j12, j21, j22 = tangent_map(u_prev, tau, w, theta_l, gamma, restitution)
        y1 = j11 * x1 + j12 * x2
        y2 = j21 * x1 + j22 * x2
        nrm = math.sqrt(y1 * y1 + y2 * y2)
        if nrm == 0.0:
            if recording:
                return sums, lengths, RIDES, i + 1
            x1 = 1.0
            x2 = 0.0
            continue
        x1 = y1 / nrm
        x2 = y2 / nrm
        if recording:
            b = min((i - n_transient) // block, n_blocks - 1)
            sums[b] += math.log(nrm)
            lengths[b] += 1
    return sums, lengths, OK, n_transient + n_record


# quantity codes of the sweep kernel
Q_FLIGHT_TIME = 0
Q_IMPACT_PHASE = 1
Q_SEPARATION = 2
Q_IMPACT_VELOCITY = 3


@njit(cache=True)
def _record(gamma, restitution, k, theta, u, n_transient, n_record, quantity, tol,
            chatter_tol, values, flight_times):
    """One Gamma of a sweep: drop ``n_transient`` flights, record ``n_record``
    values into the given rows. Returns ``(n_valid, impacts, status, k, theta, u)``
    with the take-off state after the last flight (to continue from)."""
    k, theta, wait = prepare_start(k, theta, u, gamma)
    if wait == math.inf:
        return 0, 0, OK, k, theta, 0.0
    j = 0
    impacts = 0
    for i in range(n_transient + n_record):
        th_to = theta
        u_to = u
        (k_l, theta_l, tau, w, outcome, k, theta, u, wait, steps) = advance(
            k, theta, u, gamma, restitution, tol, chatter_tol)
        if outcome == FAIL:
            return j, impacts, SOLVER_FAILED, k, theta, u
        impacts += 1
        if i >= n_transient:
            flight_times[j] = tau / TWO_PI
            if quantity == Q_FLIGHT_TIME:
                values[j] = tau / TWO_PI
            elif quantity == Q_IMPACT_PHASE:
                values[j] = theta_l
            elif quantity == Q_SEPARATION:
                values[j] = max_separation(th_to, u_to, gamma, tau)
            else:
                values[j] = w
            j += 1
        if outcome == REST:
            break
    return j, impacts, OK, k, theta, u


@njit(cache=True, parallel=True)
def sweep_starts(gammas, restitution, theta0s, u0s, n_transient, n_record, quantity, tol,
                 chatter_tol):
    """Bifurcation-diagram kernel: for every ``gammas[i]`` (in parallel
    threads), started from take-off phase ``theta0s[i]`` with relative
    velocity ``u0s[i]``, discard ``n_transient`` flights, then record
    ``n_record`` values of ``quantity`` (flight time in T, impact phase in
    [0, 2 pi), maximum separation, relative impact velocity).

    Returns ``(values, flight_times, n_valid, impacts, status)``:
    ``values[i, :n_valid[i]]`` hold the record for ``gammas[i]`` (shorter if
    the ball came to rest), ``flight_times`` the matching flight durations in T
    (to filter chattering bounces without a second sweep), ``impacts[i]``
    counts the flights computed and ``status[i]`` is ``OK`` or
    ``SOLVER_FAILED`` (no exception is raised inside the threads).
    """
    ng = gammas.shape[0]
    values = np.zeros((ng, n_record))
    flight_times = np.zeros((ng, n_record))
    n_valid = np.zeros(ng, np.int64)
    impacts = np.zeros(ng, np.int64)
    status = np.zeros(ng, np.int64)
    for ig in prange(ng):
        k0, th0 = normalize(np.int64(0), theta0s[ig])
        nv, imp, st, _, _, _ = _record(gammas[ig], restitution, k0, th0, u0s[ig], n_transient,
                                       n_record, quantity, tol, chatter_tol, values[ig],
                                       flight_times[ig])
        n_valid[ig] = nv
        impacts[ig] = imp
        status[ig] = st
    return values, flight_times, n_valid, impacts, status


@njit(cache=True)
def sweep(gammas, restitution, theta0, u0, n_transient, n_record, quantity, tol, chatter_tol):
    """:func:`sweep_starts` with one start (phase ``theta0``, relative velocity
    ``u0``) for every Gamma."""
    ng = gammas.shape[0]
    return sweep_starts(gammas, restitution, np.full(ng, theta0), np.full(ng, u0), n_transient,
                        n_record, quantity, tol, chatter_tol)


@njit(cache=True)
def sweep_continuation(gammas, restitution, theta0, u0, n_transient, n_record, quantity,
                       tol, chatter_tol):
    """Like :func:`sweep`, but Gamma by Gamma in the given order, each Gamma
    started from the take-off state the previous one ended in (numerical
    continuation of the attractor; sequential by nature). Also returns the
    final take-off phase and relative velocity, to continue from."""
    ng = gammas.shape[0]
    values = np.zeros((ng, n_record))
    flight_times = np.zeros((ng, n_record))
    n_valid = np.zeros(ng, np.int64)
    impacts = np.zeros(ng, np.int64)
    status = np.zeros(ng, np.int64)
    k, theta = normalize(np.int64(0), theta0)
    u = u0
    for ig in range(ng):
        nv, imp, st, k, theta, u = _record(gammas[ig], restitution, k, theta, u, n_transient,
                                           n_record, quantity, tol, chatter_tol, values[ig],
                                           flight_times[ig])
        n_valid[ig] = nv
        impacts[ig] = imp
        status[ig] = st
        if st != OK:
            break
        k = np.int64(0)  # only the phase in the cycle and the velocity carry over
    return values, flight_times, n_valid, impacts, status, theta, u
