# channels of modality load_axial (from the dataset's channel table)
name: load_axial
