/*
 * Loads the varistiff.vsa plugin and an MJCF into MuJoCo, steps it and frees everything:
 * the plugin's native path without Python, for valgrind (scripts/valgrind_mujoco_plugin.sh).
 * Usage: run_model PLUGIN.so MODEL.xml STEPS
 * SPDX-License-Identifier: MIT OR Apache-2.0
 */
#include <stdio.h>
#include <stdlib.h>

#include <mujoco/mujoco.h>

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s PLUGIN.so MODEL.xml STEPS\n", argv[0]);
    return 2;
  }
  mj_loadPluginLibrary(argv[1]);
  char err[1024] = "";
  mjModel* m = mj_loadXML(argv[2], NULL, err, sizeof err);
  if (!m) {
    fprintf(stderr, "load failed: %s\n", err);
    return 1;
  }
  mjData* d = mj_makeData(m);
  if (!d) {
    mj_deleteModel(m);
    return 1;
  }
  int steps = atoi(argv[3]);
  for (int i = 0; i < steps; i++) mj_step(m, d);
  mjData* copy = mj_copyData(NULL, m, d); /* the plugin's copy callback */
  mj_step(m, copy);
  mj_resetData(m, d);                     /* and its reset */
  mj_step(m, d);
  printf("t = %g, q0 = %.6f\n", d->time, d->qpos[0]);
  mj_deleteData(copy);
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
