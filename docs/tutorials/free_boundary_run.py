# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # A free-boundary run from Python, and its outputs
#
# The full nonlinear model on the half-cell $0 \le x \le \pi/k$ below a moving edge,
# integrated by the ALE finite-element solver ([Free-boundary solver](../freeboundary.md)).
# A run comes from a configuration (a TOML file, TOML text, a dict or a `RunConfig`); this
# notebook takes the example `sim_tiny.toml` (a coarse mesh and a short time: a few seconds),
# runs it, and opens what it wrote with xarray and meshio (the files ParaView opens).

# %%
import tempfile
import tomllib
from pathlib import Path

import matplotlib.pyplot as plt
import meshio
import numpy as np
import xarray as xr

import monolayer as ml
from monolayer.examples import example_path
from monolayer.freeboundary import Simulation

# %% [markdown]
# ## The configuration
#
# `monolayer examples` lists the example configurations and copies one out
# (`monolayer examples sim_tiny`); from Python, `example_path` gives the file. Every table
# and key is on the [configuration page](../reference/configuration.md).

# %%
print(example_path("sim_tiny").read_text()[:600], "...")

# %% [markdown]
# A configuration may be a dict: read the example, then ask for the ParaView fields too
# (`[output] vtk`) and no progress bar.

# %%
config = tomllib.loads(example_path("sim_tiny").read_text())
config["output"]["vtk"] = "fields"
config["output"]["progress"] = False
out = Path(tempfile.mkdtemp()) / "tiny_run"
sim = Simulation.from_config(config, output_dir=out)
print(sim)

# %% [markdown]
# ## The run
#
# `run()` goes to the configuration's `t_end`. The result has a `status` in the manner of
# `scipy.integrate.solve_ivp` (0: reached `t_end`; 1: stopped before it; -1: failed) and a
# `message`.

# %%
res = sim.run()
print(res)
print(res.status, res.success, res.message)

# %% [markdown]
# `res.timeseries` is an `xarray.Dataset` over the output times: the amplitude `L1`, the
# mean front `L_mean`, the area and its budget, ... with the parameters and solver
# settings in its attributes.

# %%
ts = res.timeseries
print(list(ts.data_vars))
print({k: ts.attrs[k] for k in ("param_Lambda", "param_beta", "param_alpha", "param_Ca", "k")})

# %% [markdown]
# The mean front follows the flat-front base flow `front_position`, and the amplitude the
# linear theory `perturbation_amplitude`, for a perturbation this small:

# %%
p = ml.Parameters(0.0, 0.0, 0.0, 0.01)
t, L1, L_mean = ts.t.values, ts.L1.values, ts.L_mean.values
lin = ml.perturbation_amplitude([1.0], t, p.Lambda, p.beta, p.alpha, p.Ca)
front = ml.front_position(t, p.Lambda, p.beta, p.alpha)
fig, ax = plt.subplots(1, 2, figsize=(10, 3.5))
ax[0].plot(t, L1, "o", label="simulation")
ax[0].plot(t, L1[0] * lin.amplitude[:, 0], "-", label="linear theory")
ax[0].set(xlabel="$t$", ylabel="$L_1$")
ax[1].plot(t, L_mean, "o", label="simulation")
ax[1].plot(t, front.L0, "-", label="flat front $L_0(t)$")
ax[1].set(xlabel="$t$", ylabel="mean front")
for a in ax:
    a.legend()
plt.show()
L1_linear = L1[0] * lin.amplitude[:, 0]
print(f"L1: largest relative difference {np.max(np.abs(L1 / L1_linear - 1)):.2e}")
print(f"mean front: largest difference {np.max(np.abs(L_mean - front.L0)):.2e}")

# %% [markdown]
# ## The files
#
# With `output_dir` the configuration's writers ran: the time series and the accepted
# steps as self-describing NetCDF files, the edge curves, a checkpoint to resume from, and
# the fields as a ParaView series (`fields.pvd` naming one `.vtu` file per output time).

# %%
print(sorted(f.name for f in out.iterdir()))

# %% [markdown]
# xarray opens the NetCDF files (engine `h5netcdf`); `status`, `success` and `message`
# are attributes of the time series, as on the result.

# %%
with xr.open_dataset(out / "timeseries.nc", engine="h5netcdf") as ds:
    print(ds.attrs["status"], ds.attrs["message"])
    print(ds.L1.values)
with xr.open_dataset(out / "edges.nc", engine="h5netcdf") as edges:
    print(edges)

# %% [markdown]
# ParaView opens `fields.pvd` (File > Open, then *Apply*: the velocity `u` and polarity `p`
# on the moving mesh, one step per output time). meshio reads the same files in Python:

# %%
vtus = sorted(out.glob("fields*.vtu"))
last = meshio.read(vtus[-1])
print(len(vtus), "snapshots;", last)
x, y = last.points[:, 0], last.points[:, 1]
u = np.linalg.norm(last.point_data["u"], axis=1)
tri = (
    last.cells_dict["triangle"]
    if "triangle" in last.cells_dict
    else last.cells_dict["triangle6"][:, :3]
)
fig, ax = plt.subplots(figsize=(5, 4))
m = ax.tripcolor(x, y, tri, u, shading="gouraud", cmap="viridis")
fig.colorbar(m, label="|u|")
ax.set(aspect="equal", xlabel="$x$", ylabel="$y$", title=f"t = {ts.t.values[-1]:g}")
plt.show()
