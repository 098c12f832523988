"""Helpers shared by the tests: independent truths (quadratures, closed forms, the paper's
values), ROS domains, polling and the scenarios several tests fly."""
