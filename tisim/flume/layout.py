"""Data layout of the flume: three channel-first arrays (see ``tisim/grid.py`` for indices).

    C [NC, nx, nz]       cell quantities
    X [NX, nx + 1, nz]   x-face quantities
    Z [NZ, nx, nz + 1]   z-face quantities (the same channels as X)
    par [NPAR]           scalars

One array per staggering keeps the kernels' argument lists short (every ndarray argument
costs ~5 us per launch here) while each channel is a contiguous [i, k] plane for stencils.
"""

import taichi as ti

# cell channels
C_F, C_P, C_GV, C_LV, C_DIAG, C_LIQ, C_SOLID, C_FNEW, C_RHS, C_Q, C_ORIENT, C_DAMP, C_CM, C_NUT = range(14)
NC = 14

# face channels (x and z faces alike)
F_U, F_UT, F_G, F_L, F_B, F_R1, F_R2, F_LVF, F_GVF, F_KNOWN, F_COEF, F_FLUX, F_THETA, F_ADV = range(14)
NF = 14
# F_ADV: the last step's momentum advection (Adams-Bashforth); NO_HISTORY where the face was dry
NO_HISTORY = 1.0e30

# parameters
(P_RHO, P_NU, P_G, P_ALPHA, P_DX, P_DZ, P_X0, P_Z0, P_INFLOW_U, P_INFLOW_TOP,
 P_THETA_MIN, P_NUT_CS, P_TIME, P_SOMMERFELD_C, P_VOF_TVD, P_VOF_REDIST) = range(16)
NPAR = 16

# boundary kinds (compile-time)
B_WALL, B_OPEN, B_INFLOW, B_WAVE, B_SOMMERFELD = 0, 1, 2, 3, 4
BOUNDARY_CODES = {"wall": B_WALL, "open": B_OPEN, "inflow": B_INFLOW, "wave": B_WAVE, "sommerfeld": B_SOMMERFELD}
# rows of the boundary-value array bc [4, nz + 1]
BC_U_LEFT, BC_W_LEFT = 0, 1


@ti.func
def grid_dims(A: ti.template(), dims: ti.template()):
    """(nx, nz) of a channel-first cell array A [*, nx, nz]: from its shape (``dims = 0``: one
    kernel for every grid) or the constants ``dims = (nx, nz)`` (a GPU backend: loops with a
    constant range launch just their threads; a run-time range launches 65536 on Vulkan)."""
    if ti.static(dims == 0):
        return A.shape[1], A.shape[2]
    else:
        return dims[0], dims[1]
