# The demo model's ninth stage: fine-tune the eighth (pvtv2_b1_dual_sim_stage8.yaml) for one pass over
# 64000 further transparency images it has never seen (close-ups of seed 51, 15.6% whole-room views of
# seed 53) and 16000 general views (seed 52), with stage 8's batches (8 + 2) and learning rate.
# Measured: 1 h 05 min on the 2-core machine (0.49 s per iteration).
#   t4t sim dataset --format trans10k     --out data/t10k_c9    --train 54000 --val 100 --test 200 --size 128x128 --seed 51
#   t4t sim dataset --format trans10k     --out data/t10k_room9 --train 10000 --val 100 --test 200 --size 96x128  --seed 53 --room-views 1
#   t4t sim dataset --format stanford2d3d --out data/s2d9       --train 16000 --val 100 --test 200 --size 128x128 --seed 52
#   t4t sim dataset --format stanford2d3d --out data/s2d        --train 0     --val 100 --test 200 --size 128x128 --seed 12  # the first stage's data/s2d: only its areas 5a/5b are used
#   for s in train validation; do mkdir -p data/t10k_mix9/$s; for d in t10k_c9 t10k_room9; do cp -rl data/$d/$s/. data/t10k_mix9/$s/; done; done
#   for a in area_1 area_2 area_3 area_4 area_6; do mkdir -p data/s2d_mix9/$a; cp -rl data/s2d9/$a/. data/s2d_mix9/$a/; done
#   cp -rl data/s2d/area_5a data/s2d/area_5b data/s2d_mix9/
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage9.yaml --data-root data/t10k_mix9 --data-root2 data/s2d_mix9 \
#             --init models/demo/t4t_demo.pth --out runs/demo9
# (--init: the shipped stage-8 weights, float16, loaded as float32)
# (64000 + 16000 images, 1 epoch = 8000 iterations; then ship runs/demo9/best.pth as in the first stage's file)
# Everything else as in the first stage's file.
_BASE_: pvtv2_b1_dual_sim.yaml
DATASET2:
    BATCH_SIZE: 2
TRAIN:
    EPOCHS: 1
    MODEL_SAVE_DIR: 'runs/demo9'
SOLVER:
    LR: 0.0002
    WARMUP:
        EPOCHS: 0.05
        FACTOR: 0.1
        METHOD: "linear"
