# The demo model's second stage: fine-tune the first stage (pvtv2_b1_dual_sim.yaml) with the
# transparency head also learning glass in whole-room views, as a walker's camera sees it (the
# close-ups alone leave glass doors and walls in room views unlearnt). Same general-head data.
#   t4t sim dataset --format trans10k --out data/t10k_room --train 2000 --val 100 --test 200 --size 96x128 --seed 13 --room-views 1
#   for s in train validation test; do mkdir -p data/t10k_mix/$s; cp -rl data/t10k/$s/. data/t10k_room/$s/. data/t10k_mix/$s/; done
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage2.yaml --data-root data/t10k_mix --data-root2 data/s2d \
#             --init runs/demo/final.pth --out runs/demo2
# (1 h 43 min on the 2-core machine; then ship runs/demo2/best.pth as in the first stage's file)
# Everything else as in the first stage's file.
_BASE_: pvtv2_b1_dual_sim.yaml
TRAIN:
    EPOCHS: 7
    MODEL_SAVE_DIR: 'runs/demo2'
SOLVER:
    LR: 0.0002
    WARMUP:
        EPOCHS: 0.2
        FACTOR: 0.1
        METHOD: "linear"
