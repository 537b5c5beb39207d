"""The machinery behind the lecture modules: compiled kernels and the fast OFF path.

Nothing here is needed to understand the lecture; each lecture module calls one function per
concept and this package decides how it runs.
"""
