"""The project's own rigs, and the generator that writes them (``python -m data.generate_rigs``)."""
