# The demo model's thirteenth stage: a third pass over stage 11's images (pvtv2_b1_dual_sim_stage11.yaml:
# 64000 transparency images, close-ups of seed 71 and 12.5% whole-room views of seed 73, and 16000
# general views of seed 72), in yet another order (SEED) at half stage 12's learning rate. Stage 12's
# second epoch gained where a further one-pass stage no longer did; this stage asks whether a third does.
#   (the data: the commands at the top of pvtv2_b1_dual_sim_stage11.yaml)
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage13.yaml --data-root data/t10k_mix11 --data-root2 data/s2d_mix11 \
#             --init models/demo/t4t_demo.pth --out runs/demo13
# (--init: the shipped stage-12 weights, float16, loaded as float32; 1 epoch = 8000 iterations)
# Everything else as in stage 12's file (and, through its _BASE_s, stages 11 and 10 and the first stage's).
_BASE_: pvtv2_b1_dual_sim_stage12.yaml
SEED: 13
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo13'
SOLVER:
    LR: 0.00005
