# The demo model's twenty-fifth stage: a second pass, in a new order (SEED: 25), over stage 24's own
# images (stage 24: the shipped stage 21 continued without the encoder's stochastic depth on 6250 new
# transparency and 2500 new general images). A second epoch over the same images added more than a
# further one-pass stage did before (stage 12); stochastic depth stays off, so the run is bitwise
# reproducible. Same learning rate as stage 24 (the model underfits: the aim is more fit, not less step).
#   (stage 24's data and run: configs/sim/pvtv2_b1_dual_sim_stage24.yaml)
#   t4t convert --checkpoint runs/demo24/best.pth --out runs/demo24/t4t_demo24.pth --model pvtv2_b1 --classes 12,13 --dtype float16 --state-dict-only
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage25.yaml --data-root data/t10k_mix24 --data-root2 data/s2d_mix24 \
#             --init runs/demo24/t4t_demo24.pth --drop-path 0 --out runs/demo25
# (1 epoch = 781 iterations)
_BASE_: pvtv2_b1_dual_sim_stage24.yaml
SEED: 25
TRAIN:
    MODEL_SAVE_DIR: 'runs/demo25'
