# The demo model's second stage: fine-tune the first stage (pvtv2_b1_dual_sim.yaml) with the
# transparency head also learning glass in whole-room views, as a walker's camera sees it (the
# close-ups alone leave glass doors and walls in room views unlearnt). Same general-head data.
#   t4t sim dataset --format trans10k --out data/t10k_room --train 2000 --val 100 --test 200 --size 96x128 --seed 13 --room-views 1
#   for s in train validation test; do mkdir -p data/t10k_mix/$s; cp -rl data/t10k/$s/. data/t10k_room/$s/. data/t10k_mix/$s/; done
#   t4t train --config configs/sim/pvtv2_b1_dual_sim_stage2.yaml --data-root data/t10k_mix --data-root2 data/s2d \
#             --init runs/demo/final.pth --out runs/demo2
# (1 h 43 min on the 2-core machine; then ship runs/demo2/best.pth as in the first stage's file)
DATASET:
    NAME: "trans10k"
    MEAN: [0.485, 0.456, 0.406]
    STD: [0.229, 0.224, 0.225]
    WORKERS: 2
DATASET2:
    NAME: "stanford2d3d"
TRAIN:
    EPOCHS: 7
    BATCH_SIZE: 8
    CROP_SIZE: (128, 128)
    BASE_SIZE: 128
    BACKBONE_PRETRAINED: False
    MODEL_SAVE_DIR: 'runs/demo2'
    SNAPSHOT_EPOCH: 1
TEST:
    BATCH_SIZE: 8
    CROP_SIZE: (128, 128)
SOLVER:
    OPTIMIZER: "adamw"
    LR: 0.0002
    WARMUP:
        EPOCHS: 0.2
        FACTOR: 0.1
        METHOD: "linear"
MODEL:
    MODEL_NAME: "PVT_FPT_JOINT"
    BACKBONE: "pvtv2_b1"
    EMB_CHANNELS: 64
AUG:
    CROP: False
    MIRROR: True
