"""Composition root: the only package that imports plants/, pymavlink and sockets together."""
