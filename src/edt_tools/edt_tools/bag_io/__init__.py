"""Bag I/O: the edt typestore, reading a bag into arrays, recovering a killed recorder's bag."""
