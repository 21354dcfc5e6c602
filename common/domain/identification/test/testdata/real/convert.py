#!/usr/bin/env python3
"""One-off conversion of the public recordings kept here to CSV (t,x,xd,f[,phase]).

Needs python3-scipy (only for this conversion; neither the build nor the tests need it).
Usage (the .mat files taken out of the source repositories with `git show COMMIT:PATH`, see
README.md):
  convert.py lever  question1a_rigid.mat lever_rigid_wall.csv
  convert.py lever  question1a_foam.mat  lever_foam.csv
  convert.py wiping demos_rim_processed_data.mat 1 wiping_rim_demo1.csv
  convert.py wiping demos_rim_processed_data.mat 3 wiping_rim_demo3.csv
"""
import sys

import numpy as np
import scipy.io as sio

# Phase labels of the rim-wiping demonstrations (1 reach, 2 wipe, 3 retract), from the
# authors' test-data/Wiping/load_wiping_dataset.m (dataset_type 1, True_states{i} of the
# i-th series of demos_rim_processed_data.mat, before their script reorders and edits it).
RIM_PHASES = {1: [234, 547, 181], 2: [208, 794, 237], 3: [243, 623, 230], 4: [284, 940, 233]}


def write(path, header, cols):
    with open(path, "w") as out:
        out.write(",".join(header) + "\n")
        for row in zip(*cols):
            out.write(",".join(v if isinstance(v, str) else "%.6g" % v for v in row) + "\n")


def lever(src, dst):
    m = sio.loadmat(src, squeeze_me=True, struct_as_record=False)
    L = float(m["L_arm"])  # lever length from the rotation axis to the hand [m]
    scope = m["scope"]
    t = scope.time
    angle = scope.signals[0].values[:, 0]  # master lever angle [rad]
    torque = scope.signals[1].values[:, 0]  # "-F_h": interaction torque at the master [Nm]
    omega = m["env_est1"].signals[0].values[:, 0]  # master lever angular velocity [rad/s]
    assert scope.signals[0].label.startswith("Lever positions (rad)")
    assert scope.signals[1].label.startswith("Interaction forces (Nm at lever)")
    write(dst, ["t", "x", "xd", "f"], [t, angle * L, omega * L, torque / L])


def wiping(src, index, dst):
    m = sio.loadmat(src, squeeze_me=True, struct_as_record=False)
    p = m["proc_data"][index - 1]
    n = p.X.shape[1]
    phases = np.repeat([1, 2, 3], RIM_PHASES[index])
    assert len(phases) == n, (len(phases), n)
    t = np.arange(n) * float(p.dt)  # the file keeps the mean sample interval only
    z, vz, fz = p.X[2], p.X_dot[2], p.X[9]  # world z [m], its velocity [m/s], sensor f_z [N]
    write(dst, ["t", "x", "xd", "f", "phase"], [t, z, vz, fz, ["%d" % s for s in phases]])


if __name__ == "__main__":
    if sys.argv[1] == "lever":
        lever(sys.argv[2], sys.argv[3])
    elif sys.argv[1] == "wiping":
        wiping(sys.argv[2], int(sys.argv[3]), sys.argv[4])
    else:
        sys.exit("convert.py: first argument must be lever or wiping")
