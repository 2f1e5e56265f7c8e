"""judder.report"""
