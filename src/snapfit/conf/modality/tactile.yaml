# channels of modality tactile (from the dataset's channel table)
name: tactile
