"""target: line_search. Gives up after 20 halvings, fewer than the 30 the spec requires at least, so steps below max_step / 2^20 are never found."""
FIND = """    while halvings <= HALVINGS:"""
REPLACE = """    while halvings <= 20:"""
