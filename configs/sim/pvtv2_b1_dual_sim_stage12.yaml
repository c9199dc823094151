# The demo model's twelfth stage: a second pass over stage 11's images (pvtv2_b1_dual_sim_stage11.yaml:
# 64000 transparency images, close-ups of seed 71 and 12.5% whole-room views of seed 73, and 16000
# general views of seed 72), in a new order (SEED) at half stage 11's learning rate. Stages 7-11 each
# saw their images once; this stage asks whether a second epoch over the same data gains what a
# further one-pass stage no longer does.
#   (the data: the commands at the top of pvtv2_b1_dual_sim_stage11.yaml)
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage12.yaml --data-root data/t10k_mix11 --data-root2 data/s2d_mix11 \
#             --init models/demo/t4t_demo.pth --out runs/demo12
# (--init: the shipped stage-11 weights, float16, loaded as float32; 1 epoch = 8000 iterations)
# Everything else as in stage 11's file (and, through its _BASE_s, stage 10's and the first stage's).
_BASE_: pvtv2_b1_dual_sim_stage11.yaml
SEED: 12
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo12'
SOLVER:
    LR: 0.0001
