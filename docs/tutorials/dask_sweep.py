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
# # A sweep on Dask
#
# A sweep maps one *job kind*, a pure function of one parameter point, over a grid and
# collects the results in one `xarray.Dataset` whose dimensions are the swept parameters
# ([Parameter sweeps](../sweeps.md)). Jobs run on [Dask](https://distributed.dask.org):
# here a local cluster of two single-threaded worker processes and a handful of points;
# the same call runs on any Dask scheduler (`scheduler="tcp://HOST:8786"`) or a batch
# system through `dask-jobqueue`.

# %%
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr
from dask.distributed import Client, LocalCluster

import monolayer as ml
from monolayer.sweep import available_kinds

for kind in available_kinds():
    print(kind)

# %% [markdown]
# ## A local cluster
#
# `monolayer.sweep` starts a `LocalCluster` itself when given nothing; here we start one and
# pass its client, so that two sweeps share it.

# %%
cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
client = Client(cluster)
print(client)

# %% [markdown]
# ## The sweep
#
# The critical contractility $\alpha_c$ (kind `critical_alpha`) and the most amplified
# mode (kind `most_unstable`) over a small $(\Lambda, \beta)$ grid. Each finished job is
# stored at once under `out`, keyed by its inputs and the package version.

# %%
out = Path(tempfile.mkdtemp())
swept = {"Lambda": [1.0, 2.0, 4.0], "beta": {"start": 0.0, "stop": 2.0, "num": 3}}
ac = ml.sweep("critical_alpha", swept=swept, out=out / "alpha_c", client=client, progress=False)
print(ac)

# %% [markdown]
# Every value is the function of one point: the sweep agrees with `critical_alpha` on
# the same grid.

# %%
direct = ml.critical_alpha(ac.Lambda.values[:, None], ac.beta.values[None, :])
difference = np.max(np.abs(ac.alpha_c.values - direct))
print(f"largest difference from ml.critical_alpha: {difference:.1e}")

# %%
km = ml.sweep(
    "most_unstable",
    fixed={"alpha": -0.5},
    swept=swept,
    out=out / "kmax",
    client=client,
    progress=False,
)
fig, ax = plt.subplots(1, 2, figsize=(10, 3.5))
ac.alpha_c.plot(x="beta", y="Lambda", ax=ax[0])
km.k_max.plot(x="beta", y="Lambda", ax=ax[1])
plt.show()

# %% [markdown]
# ## Resuming, and the file
#
# Calling the same sweep again with the same `out` skips every finished job (an
# interrupted sweep resumes where it stopped); the collected results are a NetCDF file that
# xarray opens.

# %%
again = ml.sweep("critical_alpha", swept=swept, out=out / "alpha_c", client=client, progress=False)
print("same values:", bool((again.alpha_c == ac.alpha_c).all()))
print(sorted(p.name for p in (out / "alpha_c").iterdir()))
print(xr.load_dataset(out / "alpha_c" / "results.nc", engine="h5netcdf").attrs)

# %%
client.close()
cluster.close()

# %% [markdown]
# From the command line the same sweep is a TOML file (`monolayer examples sweep_alpha_c`
# copies one out) run by `monolayer sweep FILE --workers 2`.
