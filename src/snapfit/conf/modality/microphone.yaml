# channels of modality microphone (from the dataset's channel table)
name: microphone
