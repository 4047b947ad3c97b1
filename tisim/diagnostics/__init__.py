"""Diagnostics computed from model states: deposit geometry, budgets, damage."""
