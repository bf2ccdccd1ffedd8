"""target: line_search. Searches correctly but returns max_step (the wrong variable) whatever step it found."""
PATCHES = [
    ("""            return sigma""",
     """            return max_step"""),
    ("""    return 0.0""",
     """    return max_step"""),
]
