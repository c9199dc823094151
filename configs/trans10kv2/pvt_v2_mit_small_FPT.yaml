# Reference-style (Trans4Trans / SegmenTron) settings; accepted as they are by `t4t train --config`.
DATASET:
    NAME: "transparent11"
    MEAN: [0.485, 0.456, 0.406]
    STD: [0.229, 0.224, 0.225]
    WORKERS: 8
TRAIN:
    EPOCHS: 100
    BATCH_SIZE: 4
    CROP_SIZE: (512, 512)
    BASE_SIZE: 512
    BACKBONE_PRETRAINED_PATH: "pretrained/mit_b2.pth"
    MODEL_SAVE_DIR: 'workdirs/trans10kv2/pvtv2_mit_b2_FPT'
    APEX: True
TEST:
    BATCH_SIZE: 4
    CROP_SIZE: (512, 512)
    TEST_MODEL_PATH: 'workdirs/trans10kv2/pvtv2_mit_b2_FPT/best_model.pth'

SOLVER:
    OPTIMIZER: "adamw"
    LR: 0.0001
MODEL:
    MODEL_NAME: "PVTV2_MIT_FPT"
    BACKBONE: "mit_b2"

AUG:
    CROP: False
