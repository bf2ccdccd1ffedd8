"""target: projected_gradient_descent. Updates the caller's array in place (z[:] = ...) and returns it, so the input z is changed."""
PATCHES = [
    ("""    z = np.array(z, dtype=float)  # a copy: the caller's z stays as it is
    for it in range(max_iters):""",
     """    for it in range(max_iters):"""),
    ("""        z = proj_z(z + sigma * dz)""",
     """        z[:] = proj_z(z + sigma * dz)"""),
]
