# Reference-style (Trans4Trans / SegmenTron) settings; accepted as they are by `t4t train --config`.
# The paper's Cityscapes results (pvtv2_b2) use 768x768 and multi-scale testing: add
# TRAIN.CROP_SIZE="(768, 768)" TEST.CROP_SIZE="(768, 768)" TEST.SCALES="[0.75, 1.0, 1.25]".
DATASET:
    NAME: "cityscape"
    MEAN: [0.485, 0.456, 0.406]
    STD: [0.229, 0.224, 0.225]
    WORKERS: 8
TRAIN:
    EPOCHS: 200
    BATCH_SIZE: 4
    CROP_SIZE: (512, 512)
    BASE_SIZE: 512
    BACKBONE_PRETRAINED_PATH: "pretrained/mit_b2.pth"
    MODEL_SAVE_DIR: 'workdirs/cityscapes/pvtv2_mit_b2_FPT'
    APEX: True
TEST:
    BATCH_SIZE: 4
    CROP_SIZE: (512, 512)
    TEST_MODEL_PATH: 'workdirs/cityscapes/pvtv2_mit_b2_FPT/best_model.pth'

SOLVER:
    OPTIMIZER: "adamw"
    LR: 0.00005
MODEL:
    MODEL_NAME: "PVTV2_MIT_FPT"
    BACKBONE: "mit_b2"
    EMB_CHANNELS: 128

AUG:
    CROP: True
