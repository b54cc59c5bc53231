"""Output encodings: how the network's raw output y [B, K] becomes SH [B, 3, n].

* `log_scale` (shipped): K = 1 + 3n. y[0] is the log of an overall intensity scale and y[1:] a
  channel-major shape, sh = exp(y[0]) * y[1:]. Exposure-relative HDR lighting spans orders of
  magnitude between a dim overcast frame and a frame looking away from the sun; a log scale
  makes a 10x error cost the same at every brightness, and the shape stays O(1). The graph clamps
  y[0] to [-15, 15] so exp() is always finite. Rust decodes it (`envlight.encoding = log_scale`).
* `linear`: K = 3n, sh = y (no activation).
* `softsign`: K = 3n, sh = s * softsign(y) with a learned positive scale s (the paper's softsign
  output, which is bounded to [-1, 1], given the range the exposure-relative targets need). The
  multiplication is in the graph, so it is exported as `linear`.
"""
import math

import torch
import torch.nn as nn
import torch.nn.functional as F

LOG_CLAMP = 15.0


class Encoder(nn.Module):
    name = "base"
    onnx_name = "linear"

    def __init__(self, n):
        super().__init__()
        self.n = n

    def out_dim(self):
        return 3 * self.n

    def graph_output(self, y):
        return y

    def decode(self, g):
        """graph output -> sh [B, 3, n] (mirrors the Rust decoder)."""
        return g.view(g.shape[0], 3, self.n)


class Linear(Encoder):
    name = "linear"


class Softsign(Encoder):
    name = "softsign"

    def __init__(self, n, init_scale=4.0):
        super().__init__(n)
        self.log_s = nn.Parameter(torch.tensor(math.log(init_scale)))

    def graph_output(self, y):
        return torch.exp(self.log_s) * F.softsign(y)


class LogScale(Encoder):
    name = "log_scale"
    onnx_name = "log_scale"

    def out_dim(self):
        return 1 + 3 * self.n

    def graph_output(self, y):
        return torch.cat([torch.clamp(y[:, :1], -LOG_CLAMP, LOG_CLAMP), y[:, 1:]], dim=1)

    def decode(self, g):
        return (torch.exp(g[:, :1]) * g[:, 1:]).view(g.shape[0], 3, self.n)


def build(name, n):
    return {"linear": Linear, "softsign": Softsign, "log_scale": LogScale}[name](n)
