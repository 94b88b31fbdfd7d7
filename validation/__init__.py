"""Runnable validation cases of the FvK engine against exact solutions."""
