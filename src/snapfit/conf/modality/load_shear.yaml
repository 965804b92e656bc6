# channels of modality load_shear (from the dataset's channel table)
name: load_shear
