# channels of modality accelerometer (from the dataset's channel table)
name: accelerometer
