"""Workspace analysis of the arm (thesis ch. 2): zones of solution types and the service angle."""
