from ._not_written import not_written


def catmull_rom_interpolation(keyframes, t):
    """Interpolate Euler angles between keyframes with a Catmull-Rom spline.

    Parameters
    ----------
    keyframes : list of (float, (3,) array_like)
        Pairs ``(t_i, p_i)``: a time in seconds and the angles (degrees) at
        that time, sorted by strictly increasing time.
    t : float
        Query time in seconds.

    Returns
    -------
    (3,) float ndarray
        The interpolated angles:

        * no keyframes: raise ``ValueError``; one keyframe: its value;
        * ``t <= t_0`` gives ``p_0`` and ``t >= t_last`` gives ``p_last``
          (no extrapolation, no looping: looping is the caller's
          ``t % duration``);
        * otherwise, with ``t_i <= t < t_{i+1}``, ``h = t_{i+1} - t_i`` and
          ``s = (t - t_i) / h``, the cubic Hermite curve
          ``(2s³-3s²+1) p_i + (s³-2s²+s) h m_i + (-2s³+3s²) p_{i+1} + (s³-s²) h m_{i+1}``
          with tangents (units: degrees per second)
          ``m_i = (p_{i+1} - p_{i-1}) / (t_{i+1} - t_{i-1})`` at interior keys,
          ``m_0 = (p_1 - p_0) / (t_1 - t_0)`` at the first key and
          ``m_last = (p_last - p_{last-1}) / (t_last - t_{last-1})`` at the last.

    Raises
    ------
    ValueError
        If there are no keyframes or the times are not strictly increasing.
    """
    not_written("catmull_rom_interpolation")
