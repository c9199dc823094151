# The demo model's recipe: dual-head pvtv2_b1 (Trans4Trans-T with the PVT v2 encoder; transparency
# head first, general second) trained from scratch on the synthetic world (`t4t sim dataset`), at a
# size that trains on a 2-core machine within a session. The two datasets come from different seeds,
# so the shared encoder sees 8000 different scenes.
#   t4t sim dataset --format trans10k     --out data/t10k --train 4000 --val 100 --test 200 --size 128x128 --seed 11
#   t4t sim dataset --format stanford2d3d --out data/s2d  --train 4000 --val 100 --test 200 --size 128x128 --seed 12
#   t4t train --config configs/sim/pvtv2_b1_dual_sim.yaml --data-root data/t10k --data-root2 data/s2d --out runs/demo
# Then ship it (float16, about 27 MB):
#   t4t convert --checkpoint runs/demo/best.pth --out models/demo/t4t_demo.pth --model pvtv2_b1 --dtype float16 --state-dict-only
DATASET:
    NAME: "trans10k"
    MEAN: [0.485, 0.456, 0.406]
    STD: [0.229, 0.224, 0.225]
    WORKERS: 2
DATASET2:
    NAME: "stanford2d3d"
TRAIN:
    EPOCHS: 10
    BATCH_SIZE: 8
    CROP_SIZE: (128, 128)
    BASE_SIZE: 128
    BACKBONE_PRETRAINED: False
    MODEL_SAVE_DIR: 'runs/demo'
    SNAPSHOT_EPOCH: 1
TEST:
    BATCH_SIZE: 8
    CROP_SIZE: (128, 128)
SOLVER:
    OPTIMIZER: "adamw"
    LR: 0.0003
MODEL:
    MODEL_NAME: "PVT_FPT_JOINT"
    BACKBONE: "pvtv2_b1"
    EMB_CHANNELS: 64
AUG:
    CROP: False
    MIRROR: True
