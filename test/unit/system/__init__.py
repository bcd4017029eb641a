"""Behaviour across rooms, in-process: the simulated arm and the controller's core together."""
