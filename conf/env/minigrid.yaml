# Any stock minigrid env: python -m carrt.run env=minigrid env.id=MiniGrid-KeyCorridorS6R3-v0
name: minigrid
id: MiniGrid-DoorKey-8x8-v0
kwargs: {}
