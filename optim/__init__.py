"""Optimisation, studies and reports of the tyre-wear engine (uses models/ for all physics)."""
