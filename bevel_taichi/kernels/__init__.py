"""Taichi kernels: the model's right-hand side, RK tableaus and sweep kernels."""

__all__: list[str] = []
